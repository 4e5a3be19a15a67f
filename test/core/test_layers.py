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

"""The package's layers: core/ needs nothing else, output/ no ROS, no command imports another.

benchmarks/ (bench's sections) may use core/, output/ and ros/; nothing but a command uses it.
"""
import ast
import re
import subprocess
import sys
from pathlib import Path
from typing import List, Set

PACKAGE = Path(__file__).resolve().parents[2] / 'pm_joint_ros'
COMMANDS = {'sil', 'study', 'sweep', 'bench', 'plot', 'plant', 'controller', 'record', 'tune',
            'identify'}
ROS_IMPORT = re.compile(r'^\s*(import|from)\s+(rclpy|\w+_msgs|\w+_srvs)\b', re.M)


def package_imports(path: Path) -> Set[str]:
    """The package modules ``path`` imports, as dotted names relative to pm_joint_ros."""
    module = path.relative_to(PACKAGE).with_suffix('').parts
    found: Set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base: List[str] = list(module[:len(module) - node.level])
            elif node.module and node.module.split('.')[0] == 'pm_joint_ros':
                base = []
            else:
                continue
            target = base + [p for p in (node.module or '').split('.') if p and
                             p != 'pm_joint_ros']
            found.add('.'.join(target) if node.module else '.'.join(base))
            if not node.module:
                found.update('.'.join(base + [a.name]) for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name[len('pm_joint_ros.'):] for a in node.names
                         if a.name.startswith('pm_joint_ros.'))
    return found


def test_the_commands_are_the_top_level_modules():
    assert {p.stem for p in PACKAGE.glob('*.py')} - {'__init__'} == COMMANDS


def test_no_command_imports_another_command():
    for name in COMMANDS:
        imported = {m.split('.')[0] for m in package_imports(PACKAGE / f'{name}.py')}
        assert not imported & (COMMANDS - {name}), name


def test_the_commands_import_only_the_layers():
    for name in COMMANDS:
        imported = {m.split('.')[0] for m in package_imports(PACKAGE / f'{name}.py')}
        assert imported <= {'core', 'ros', 'output', 'benchmarks'}, name


def test_benchmarks_use_the_core_output_and_ros_only():
    for path in (PACKAGE / 'benchmarks').glob('*.py'):
        assert all(m.split('.')[0] in ('core', 'output', 'ros', 'benchmarks')
                   for m in package_imports(path)), path


def test_only_the_commands_use_the_benchmarks():
    for layer in ('core', 'output', 'ros'):
        for path in (PACKAGE / layer).glob('*.py'):
            assert 'benchmarks' not in {m.split('.')[0] for m in package_imports(path)}, path


def test_the_core_imports_nothing_of_the_rest_of_the_package_nor_ros():
    for path in (PACKAGE / 'core').rglob('*.py'):
        assert all(m.startswith('core') for m in package_imports(path)), path
        assert not ROS_IMPORT.search(path.read_text()), path


def test_output_uses_the_core_only_and_no_ros():
    for path in (PACKAGE / 'output').rglob('*.py'):
        assert all(m.split('.')[0] in ('core', 'output') for m in package_imports(path)), path
        assert not ROS_IMPORT.search(path.read_text()), path


def test_importing_the_core_the_study_the_sweep_and_the_bench_loads_no_ros_module():
    code = ('import sys, pm_joint_ros.core.simulation, pm_joint_ros.core.parameters, '
            'pm_joint_ros.study, pm_joint_ros.sweep, pm_joint_ros.core.sweep_runs, '
            'pm_joint_ros.output.report, pm_joint_ros.output.sweep_figures, '
            'pm_joint_ros.bench, pm_joint_ros.benchmarks.controller, '
            'pm_joint_ros.benchmarks.compensator, pm_joint_ros.benchmarks.offline, '
            'pm_joint_ros.benchmarks.sweep; '
            'print(sorted(m for m in sys.modules if "rclpy" in m or m.endswith("_msgs")))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '[]'
