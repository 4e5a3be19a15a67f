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

"""tune: the scores, the bound, one result on any backend, a killed tune resumed, bad files."""
import contextlib
import csv
import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import List

import pytest

from pm_joint_ros import tune
from pm_joint_ros.core.scenarios import load_scenario
from pm_joint_ros.core.study_runs import controller_for, controller_values, row, run
from pm_joint_ros.core.tuning import cvar, fail_fraction, failure_bound, load_tune_file

# Case 1 with its dead-zone drawn; 1 s runs, so that a tune of a few trials takes seconds
SWEEP = """\
scenario: case1_deadzone
controller: adaptive_inverse:inverse
count: 20
seed: 3
duration: 1.0
bars: {rms_e1: 0.3, max_u_after_1s: 6.0}
parameters:
  deadzone_lower: {uniform: [-5.0, -1.0]}
  deadzone_upper: {uniform: [1.0, 5.0]}
"""
TUNE = """\
sweep: sweep.yaml
gains:
  k: {uniform: [2.0, 20.0]}
  alpha: {log_uniform: [0.05, 5.0]}
trials: 5
draws: 3
certify: 4
population: 4
seed: 1
"""


def tune_file(tmp_path: Path, text: str = TUNE, sweep: str = SWEEP) -> Path:
    (tmp_path / 'sweep.yaml').write_text(sweep)
    path = tmp_path / 'tune.yaml'
    path.write_text(text)
    return path


def trials_of(out: Path):
    with (out / 'trials.csv').open() as f:
        return list(csv.DictReader(f))


def test_cvar_is_the_mean_of_the_worst_tail_and_pass_rate_counts_excess_above_one():
    assert cvar([0.5, 1.0, 2.0, 4.0], 0.5) == 3.0
    # cvar_0.9 of 64 draws is the mean of the worst ceil(6.4) = 7
    assert cvar([1.0] * 57 + [8.0] * 7, 0.9) == 8.0
    assert fail_fraction([0.5, 1.0, 1.01, 3.0]) == 0.5


def test_no_failure_in_300_runs_bounds_the_failure_probability_at_1_percent_at_95_percent():
    assert failure_bound(0, 300) == pytest.approx(1 - 0.05 ** (1 / 300), rel=1e-9)
    assert 0.0099 < failure_bound(0, 300) < 0.0100
    # Clopper-Pearson: at the bound, 3 or fewer failures in 300 runs have probability 5 %
    assert failure_bound(3, 300) == pytest.approx(0.02564, abs=1e-5)
    assert sum(math.comb(300, i) * 0.02564 ** i * (1 - 0.02564) ** (300 - i)
               for i in range(4)) == pytest.approx(0.05, abs=1e-4)


def test_a_candidates_rows_are_the_studys_runs_of_the_sets_draws_with_its_gains(tmp_path):
    settings = load_tune_file(tune_file(tmp_path))
    gains = {'k': 12.5, 'alpha': 0.3}
    runs = settings.runs([gains])
    rows = tune.Scorer().rows(runs)
    assert len(rows) == settings.draws == 3
    for (candidate, draw), r in zip(runs, rows):
        scenario, overrides = candidate.scenario_of(draw)
        assert overrides == gains
        assert scenario.plant['deadzone_lower'] == settings.uset.values(draw)['deadzone_lower']
        result = run(scenario, settings.uset.controller, 1.0, overrides=overrides)
        expected = row(scenario, settings.uset.controller, scenario.control_rate, 1.0, result)
        assert {k: r[k] for k in expected} == expected
    law = controller_for(scenario, settings.uset.controller, overrides).law
    assert (law.gains.k, law.gains.alpha) == (12.5, 0.3)


def test_the_tune_writes_a_scenario_file_with_the_best_gains_that_loads_as_it_is(tmp_path):
    out = tmp_path / 'out'
    assert tune.main([str(tune_file(tmp_path)), '--workers', '0', '--out', str(out)]) == 0
    summary = json.loads((out / 'summary.json').read_text())
    trials = trials_of(out)
    assert [t['state'] for t in trials] == ['COMPLETE'] * 5
    assert (float(trials[0]['k']), float(trials[0]['alpha'])) == (8.0, 0.12)  # the preset's
    assert summary['baseline']['gains'] == {'k': 8.0, 'alpha': 0.12}
    best = min(trials, key=lambda t: float(t['loss']))
    assert summary['best']['gains'] == {'k': float(best['k']), 'alpha': float(best['alpha'])}
    scenario = load_scenario(out / 'best.yaml')
    assert (scenario.controller['k'], scenario.controller['alpha']) == \
        (float(best['k']), float(best['alpha']))
    assert scenario.controller['law'] == 'adaptive_inverse'
    certification = summary['certification']
    assert certification['runs'] == 4 and certification['seed'] == 1003
    assert certification['failures'] == 4 - certification['passed']
    assert len((out / 'certification' / 'rows.jsonl').read_text().splitlines()) == 4
    assert (out / 'objective.png').stat().st_size > 0


def test_a_tune_files_controller_replaces_the_sets_and_its_gains_are_trial_0(tmp_path):
    # the sweep file's controller is adaptive_inverse:inverse (k 8, alpha 0.12)
    settings = load_tune_file(tune_file(tmp_path, TUNE.replace(
        'gains:', 'controller: adaptive_nn:default\ngains:')))
    assert settings.uset.controller == 'adaptive_nn:default'
    assert tune.baseline_gains(settings) == {'k': 8.0, 'alpha': 0.1}
    candidate, draw = settings.runs([{'k': 12.5, 'alpha': 0.3}])[0]
    scenario, overrides = candidate.scenario_of(draw)
    assert controller_values(scenario, candidate.controller, overrides)['law'] == 'adaptive_nn'


def test_one_and_two_workers_give_the_same_trials_and_best_gains(tmp_path):
    path = tune_file(tmp_path)
    for workers in ('1', '2'):
        assert tune.main([str(path), '--workers', workers, '--no-figures',
                          '--out', str(tmp_path / workers)]) == 0
    assert trials_of(tmp_path / '1') == trials_of(tmp_path / '2')
    best = [json.loads((tmp_path / w / 'summary.json').read_text())['best'] for w in '12']
    assert best[0] == best[1]


def _states_kill_mid_generation(db: Path, process: subprocess.Popen) -> List[str]:
    """SIGKILL the tune at the first state with a complete trial and a running one; its states.

    Each look holds the database's exclusive lock, so the tune cannot write while the test
    reads and kills: what is read is what the kill leaves. Between looks the tune may write (a
    few transactions at most); a generation's scoring writes nothing, so no state with a
    running trial beside a complete one goes unseen, whatever the machine's speed.
    """
    deadline = time.monotonic() + 300
    while not db.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    with contextlib.closing(sqlite3.connect(db, timeout=60, isolation_level=None)) as conn:
        while process.poll() is None and time.monotonic() < deadline:
            conn.execute('BEGIN EXCLUSIVE')
            try:
                states = [s for (s,) in conn.execute('SELECT state FROM trials ORDER BY number')]
            except sqlite3.OperationalError:      # no tables yet: the study is being created
                states = []
            if 'COMPLETE' in states and 'RUNNING' in states:
                process.send_signal(signal.SIGKILL)
                process.wait()
                conn.execute('ROLLBACK')
                return states
            conn.execute('ROLLBACK')
            time.sleep(0.002)
    process.kill()
    return []


def test_a_tune_killed_mid_generation_and_resumed_finishes_every_trial_once(tmp_path):
    text = TUNE.replace('trials: 5', 'trials: 9').replace('draws: 3', 'draws: 12')
    path = tune_file(tmp_path, text)
    out = tmp_path / 'killed'
    command = [sys.executable, '-m', 'pm_joint_ros.tune', str(path), '--workers', '0',
               '--no-figures', '--out', str(out)]
    process = subprocess.Popen(command, stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    states = _states_kill_mid_generation(out / 'study.db', process)
    assert 'RUNNING' in states and 1 <= states.count('COMPLETE') < 9, states
    assert subprocess.run(command + ['--resume'], capture_output=True).returncode == 0
    trials = trials_of(out)
    complete = [t for t in trials if t['state'] == 'COMPLETE']
    assert len(complete) == 9 and all(t['k'] and t['alpha'] for t in complete)
    assert len({(t['k'], t['alpha']) for t in complete}) == 9    # no trial scored twice
    # the one trial that may fail: caught while its gains were drawn (drawn again after)
    assert all(not (t['k'] and t['alpha']) for t in trials if t['state'] != 'COMPLETE')
    assert len(trials) - len(complete) <= 1


@pytest.mark.parametrize('baseline', [False, True])
def test_a_trial_killed_while_its_gains_were_drawn_is_failed_not_scored_and_drawn_again(
        tmp_path, capsys, baseline):
    import optuna
    path = tune_file(tmp_path)
    out = tmp_path / 'out'
    assert tune.main([str(path), '--workers', '0', '--no-figures', '--out', str(out)]) == 0
    study = optuna.load_study(study_name='tune', storage=f"sqlite:///{out / 'study.db'}")
    if baseline:           # the baseline's gains (trial 0's), enqueued as the tune does
        study.enqueue_trial(study.trials[0].params, user_attrs={'baseline': True})
    killed = study.ask()
    killed.suggest_float('k', 2.0, 20.0)          # of the two gains, only k was written
    tune_text = path.read_text().replace('trials: 5', 'trials: 6')
    study.set_user_attr('tune_file', tune_text)
    path.write_text(tune_text)
    capsys.readouterr()
    assert tune.main([str(path), '--workers', '0', '--no-figures', '--out', str(out),
                      '--resume']) == 0
    assert f'trial {killed.number} was stopped while its gains were drawn (no alpha)' in \
        capsys.readouterr().err
    trials = trials_of(out)
    assert [t['state'] for t in trials] == ['COMPLETE'] * 5 + ['FAIL', 'COMPLETE']
    assert all(t['k'] and t['alpha'] for t in trials if t['state'] == 'COMPLETE')
    # the queued baseline is asked again (trial 0's gains); else CMA-ES draws new ones
    first, again = ((trials[i]['k'], trials[i]['alpha']) for i in (0, 6))
    assert (again == first) == baseline


@pytest.mark.parametrize('entry, text, words', [
    ('gains', "  rate_va: {uniform: [0.5, 2.0]}\n  radius: {uniform: [0.01, 0.02]}\n",
     "'radius' is not a controller parameter"),
    ('gains', "  k: {uniform: [0.0, 10.0]}\n", "'k'"),
    ('gains', "  kk: {uniform: [1.0, 10.0]}\n", "'kk'"),
    ('trials', None, "'trials' = 0"),
    ('controller', None, "'controller' = 'pid'"),
])
def test_a_bad_tune_file_ends_with_status_2_and_one_line_naming_file_and_entry(
        tmp_path, capsys, entry, text, words):
    given = TUNE.replace('trials: 5', 'trials: 0') if entry == 'trials' else \
        TUNE.replace('gains:', 'controller: pid\ngains:') if entry == 'controller' else \
        TUNE.split('gains:\n')[0] + 'gains:\n' + text + 'trials: 5\ndraws: 3\ncertify: 4\n'
    path = tune_file(tmp_path, given)
    assert tune.main([str(path), '--workers', '0', '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and words in err, err
    assert not (tmp_path / 'out' / 'study.db').exists()


def test_a_finished_tune_is_not_overwritten_and_resumes_only_with_its_own_file(tmp_path, capsys):
    path = tune_file(tmp_path, TUNE.replace('trials: 5', 'trials: 1'))
    out = tmp_path / 'out'
    assert tune.main([str(path), '--workers', '0', '--no-figures', '--out', str(out)]) == 0
    assert tune.main([str(path), '--workers', '0', '--out', str(out)]) == 2
    assert '--resume' in capsys.readouterr().err
    path.write_text(path.read_text().replace('seed: 1', 'seed: 2'))
    assert tune.main([str(path), '--workers', '0', '--resume', '--out', str(out)]) == 2
    assert 'not the tune file' in capsys.readouterr().err
    assert math.isfinite(float(trials_of(out)[0]['loss']))
    assert os.path.getsize(out / 'study.db') > 0


@pytest.mark.parametrize('name', ['real_actuator', 'realistic_joint', 'realistic_joint_local',
                                  'realistic_joint_from_preset',
                                  'case1_encoder', 'case2_encoder', 'case1_valve', 'case2_valve'])
def test_the_shipped_tune_files_load_and_start_from_their_controllers_gains(name):
    settings = load_tune_file(Path(__file__).parents[2] / 'config' / 'tune' / f'{name}.yaml')
    assert (settings.draws, settings.certify) == (64, 300) and settings.trials >= 150
    baseline = tune.baseline_gains(settings)
    values = controller_values(settings.uset.scenario, settings.uset.controller)
    assert baseline == {d.name: values[d.name] for d in settings.gains}
