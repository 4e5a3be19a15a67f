# Copyright 2026 pm_joint_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The lint tests of an ament_python package: flake8, pep257 and a copyright/licence header.

ament_flake8 and ament_pep257 come from the ros-jazzy-ament-* wheels. ament_copyright has no
wheel on PyPI, so the last test checks what it checks for the Apache-2.0 licence of package.xml:
the LICENSE file and the licence header of every source file.
"""
import os
import re
import subprocess
from pathlib import Path

from ament_flake8.main import main_with_errors
from ament_pep257.main import main as pep257_main
import pytest

ROOT = Path(__file__).resolve().parent.parent
SOURCES = ['pm_joint_ros', 'test', 'tools', 'setup.py']
NOTICE = re.compile(r'^# Copyright 20\d\d \S', re.M)
LICENCE = '# Licensed under the Apache License, Version 2.0 (the "License");'


@pytest.fixture(autouse=True)
def at_the_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    rc, errors = main_with_errors(argv=['--config', 'setup.cfg', *SOURCES])
    assert rc == 0, f'{len(errors)} flake8 errors:\n' + '\n'.join(errors)


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    # ament's convention, but: the summary on the docstring's first line (D212, not D213);
    # summaries that say what a thing is as well as imperative ones (D401 off); a summary may
    # start with a symbol of the paper, such as u or phi (D403 off)
    assert pep257_main(argv=[*SOURCES, '--add-ignore', 'D213', 'D401', 'D403',
                             '--add-select', 'D212']) == 0, 'pep257 errors: see the output above'


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright_every_source_file_has_the_licence_header_of_package_xml():
    assert '<license>Apache-2.0</license>' in (ROOT / 'package.xml').read_text()
    assert 'Apache License\n                           Version 2.0' in \
        (ROOT / 'LICENSE').read_text()
    tracked = subprocess.run(['git', 'ls-files', '--cached', '--others', '--exclude-standard',
                              '*.py', '*.sh', '.ci/run'], capture_output=True, text=True,
                             check=True, cwd=ROOT).stdout.split()
    assert tracked
    heads = {f: '\n'.join(Path(f).read_text().splitlines()[:16]) for f in tracked
             if os.path.exists(f)}
    missing = [f for f, head in heads.items() if not (NOTICE.search(head) and LICENCE in head)]
    assert not missing, 'no licence header: ' + ', '.join(missing)
