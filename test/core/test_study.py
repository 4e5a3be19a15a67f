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

"""The offline study command, end to end on a short duration."""
import json

from pm_joint_ros import study
from pm_joint_ros.core.scenarios import load_scenario, scenario_path

from scenario_runs import CONFIG


def test_study_writes_one_row_per_scenario_and_controller(tmp_path, capsys):
    """A row for each scenario file of the study and each of its controllers, in that order.

    The CSV holds a header line and a line per row.
    """
    assert study.main(['--duration', '0.5', '--out', str(tmp_path), '--no-figures']) == 0
    rows = json.loads((tmp_path / 'study.json').read_text())
    scenarios = [load_scenario(scenario_path(name)) for name in study.SCENARIOS]
    pairs = [(s.name, study.row_name(s, c)) for s in scenarios for c in study.CONTROLLERS]
    assert len(set(pairs)) == len(study.SCENARIOS) * len(study.CONTROLLERS)
    assert [(r['scenario'], r['controller']) for r in rows] == pairs
    assert set(study.ROW_KEYS) == set(rows[0])
    assert (tmp_path / 'study.csv').read_text().count('\n') == 1 + len(pairs)
    assert '| case2_deadzone ' in capsys.readouterr().out


def test_study_draws_a_figure_per_row_and_the_overlay_of_a_scenario(tmp_path):
    assert study.main(['--duration', '0.5', '--out', str(tmp_path),
                       '--scenario', 'case2_deadzone']) == 0
    figures = sorted(path.name for path in tmp_path.glob('*.png'))
    assert len(figures) == len(study.CONTROLLERS) + 1
    assert 'case2_deadzone_e1_overlay.png' in figures
    assert (tmp_path / 'case2_deadzone_adaptive_nn_default.png').stat().st_size > 10_000
    assert (tmp_path / 'case2_deadzone_adaptive_nn.png').stat().st_size > 10_000


def test_the_files_own_controller_is_the_row_named_by_its_law_and_presets_say_so(tmp_path):
    assert study.main(['--duration', '0.2', '--out', str(tmp_path), '--scenario',
                       'case1_deadzone', '--no-figures']) == 0
    rows = json.loads((tmp_path / 'study.json').read_text())
    assert [(r['controller'], r['gains']) for r in rows] == [
        ('adaptive_nn', 'file'), ('adaptive_nn:default', 'preset'),
        ('adaptive_nn:paper', 'preset'), ('pd:default', 'preset'),
        ('nn_no_compensator:default', 'preset'), ('oracle_inverse:default', 'preset'),
        ('adaptive_inverse:inverse', 'preset'), ('adaptive_inverse:inverse_valve', 'preset'),
        ('adaptive_inverse:inverse_observer', 'preset')]


def test_a_gain_edited_in_the_scenario_file_changes_the_files_row(tmp_path):
    source = (CONFIG / 'case1_deadzone.yaml').read_text()
    assert '    preset: default\n' in source
    rms = {}
    for k in ('6.0', '8.0'):
        edited = tmp_path / f'k{k}.yaml'
        edited.write_text(source.replace('    preset: default\n',
                                         f'    preset: default\n    k: {k}\n'))
        out = tmp_path / f'out{k}'
        assert study.main(['--duration', '2', '--out', str(out), '--scenario', str(edited),
                           '--controller', 'file', '--controller', 'adaptive_nn:default',
                           '--no-figures']) == 0
        rows = json.loads((out / 'study.json').read_text())
        rms[k] = [r['rms_e1'] for r in rows]
    assert rms['6.0'][0] != rms['8.0'][0]            # the file's row follows the file's k
    assert rms['6.0'][1] == rms['8.0'][1]            # the preset's row does not
    assert rms['8.0'][0] == rms['8.0'][1]            # k = 8.0 is the default preset's value


def test_study_options_choose_scenario_controller_and_rate(tmp_path):
    assert study.main(['--duration', '0.2', '--out', str(tmp_path), '--scenario',
                       'case1_deadzone', '--controller', 'pd:default', '--rate', '500',
                       '--no-figures']) == 0
    rows = json.loads((tmp_path / 'study.json').read_text())
    assert [(r['scenario'], r['controller'], r['control_rate']) for r in rows] == [
        ('case1_deadzone', 'pd:default', 500.0)]
    assert not list(tmp_path.glob('*.png'))


def test_study_refuses_a_bad_scenario_in_one_line(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('plant:\n  ros__parameters:\n    b0: 0.0\n')
    assert study.main(['--scenario', str(bad), '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count('\n') == 0 and "'b0'" in err and 'bad.yaml' in err


def test_study_random_deadzones_runs_both_plants_and_writes_a_summary(tmp_path, capsys):
    assert study.main(['--duration', '0.5', '--out', str(tmp_path), '--random-deadzones', '2',
                       '--seed', '5', '--controller', 'pd:default', '--controller',
                       'oracle_inverse:default']) == 0
    rows = json.loads((tmp_path / 'study.json').read_text())
    assert [r['scenario'] for r in rows[::2]] == ['case1_deadzone_rdz00', 'case1_deadzone_rdz01',
                                                  'case2_deadzone_rdz00', 'case2_deadzone_rdz01']
    assert rows[0]['deadzone_lower'] == rows[4]['deadzone_lower'] != rows[2]['deadzone_lower']
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert [(s['plant'], s['controller'], s['runs']) for s in summary] == [
        ('case1_deadzone', 'pd:default', 2), ('case1_deadzone', 'oracle_inverse:default', 2),
        ('case2_deadzone', 'pd:default', 2), ('case2_deadzone', 'oracle_inverse:default', 2)]
    assert all(s['within_bars'] == 0 for s in summary)   # 0.5 s: no steady state yet
    assert not list(tmp_path.glob('*.png'))
    assert '| case2_deadzone | oracle_inverse:default |' in capsys.readouterr().out
