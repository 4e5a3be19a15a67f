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

"""The sweep: sampling, runs equal to the study's, backends, a killed worker, bad input, rerun."""
import dataclasses
import json
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from pm_joint_ros import sweep
from pm_joint_ros.core import sweep_runs
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.study_runs import controller_for, row, run
from pm_joint_ros.core.uncertainty import load_uncertainty_set

# 3 draws x a grid of 2 = 6 runs of 2 s of Case 1 under adaptive_inverse:inverse
SMALL = """\
scenario: case1_deadzone
controller: adaptive_inverse:inverse
count: 3
seed: 7
duration: 2.0
bars: {rms_e1: 0.21, max_u_after_1s: 4.0}
parameters:
  deadzone_lower: {uniform: [-5.0, -1.0]}
  slope_upper: {log_uniform: [0.5, 1.5]}
  deadzone_upper: {grid: [2.0, 5.0]}
"""


def write(tmp_path: Path, text: str, name: str = 'sweep.yaml') -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.fixture
def small(tmp_path):
    return load_uncertainty_set(write(tmp_path, SMALL))


def one_by_one(uset):
    """The runs done one by one with the study's run() on the scenario with the values put in."""
    base = load_scenario(scenario_path('case1_deadzone'))
    rows = []
    for i in range(uset.runs):
        values = uset.values(i)
        scenario = dataclasses.replace(base, name=f'case1_deadzone_run{i}',
                                       plant={**base.plant, **values})
        result = run(scenario, 'adaptive_inverse:inverse', 2.0)
        rows.append({'run': i, 'sweep_seed': 7, 'draw': i // 2, **values,
                     **row(scenario, 'adaptive_inverse:inverse', 1000.0, 2.0, result)})
    return rows


def test_run_i_takes_grid_point_i_mod_g_and_draw_i_div_g_from_its_own_generator(small):
    assert small.runs == 6
    for i in range(6):
        rng = np.random.default_rng([7, i // 2])
        lower = rng.uniform(-5.0, -1.0)
        upper_slope = np.exp(rng.uniform(np.log(0.5), np.log(1.5)))
        assert small.values(i) == {'deadzone_lower': lower, 'slope_upper': upper_slope,
                                   'deadzone_upper': (2.0, 5.0)[i % 2]}


def test_a_small_sweep_equals_its_six_runs_done_one_by_one_with_the_study_bit_for_bit(
        small, tmp_path):
    rows = sweep.sweep(small, tmp_path / 'out', backend='local', chunk=4, progress=False)
    assert rows == one_by_one(small)
    assert sweep.read_rows(tmp_path / 'out') == rows          # JSON keeps every bit
    assert (tmp_path / 'out' / 'rows.csv').read_text().count('\n') == 7


def test_the_dask_backend_on_a_local_cluster_of_two_workers_equals_the_local_one(
        small, tmp_path):
    local = sweep.sweep(small, tmp_path / 'local', backend='local', progress=False)
    dask = sweep.sweep(small, tmp_path / 'dask', backend='dask', workers=2, chunk=1,
                       progress=False)
    assert dask == local and len(dask) == 6


def worker_environment() -> tuple:
    return os.environ.get('MALLOC_TRIM_THRESHOLD_'), os.environ.get('OMP_NUM_THREADS')


def test_a_local_clusters_workers_keep_glibcs_trim_threshold_instead_of_dasks_64_kib(
        monkeypatch):
    # Dask's own 65536 made every batch of (B, n) arrays give its pages back: 20 % slower
    from distributed import Client
    monkeypatch.delenv('MALLOC_TRIM_THRESHOLD_', raising=False)
    with sweep_runs.local_cluster(1) as cluster, Client(cluster) as client:
        environments = list(client.run(worker_environment).values())
    assert environments == [(None, '1')]        # Dask's one thread for numpy's libraries kept


def interrupted_tasks(dask_scheduler) -> int:
    """Tasks that were running on a worker when it died (the scheduler's count)."""
    return sum(task.suspicious for task in dask_scheduler.tasks.values())


def kill_a_busy_worker(client, killed: list) -> None:
    """SIGKILL the process of a worker running a chunk; wait until the scheduler has lost it.

    Its nanny starts a new worker; the chunk the dead one was running is run again.
    """
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            while busy[0] in client.scheduler_info()['workers'] and \
                    time.monotonic() < deadline:
                time.sleep(0.01)
            lost = busy[0] not in client.scheduler_info()['workers']
            killed.append((lost, client.run_on_scheduler(interrupted_tasks)))
            return
        time.sleep(0.01)


def test_a_worker_killed_mid_sweep_loses_no_run_and_changes_no_row(tmp_path):
    uset = load_uncertainty_set(write(tmp_path, SMALL.replace('count: 3', 'count: 4')
                                      .replace('duration: 2.0', 'duration: 3.0')))
    killed: list = []
    rows = sweep.sweep(uset, tmp_path / 'dask', backend='dask', workers=2, chunk=2,
                       progress=False, on_client=lambda c: kill_a_busy_worker(c, killed))
    [(lost, interrupted)] = killed      # one worker killed, and lost holding 1 or 2 chunks
    assert lost and interrupted >= 1
    assert [r['run'] for r in rows] == list(range(8))
    assert rows == sweep.sweep(uset, tmp_path / 'local', backend='local', progress=False)


def test_rows_do_not_depend_on_the_chunk_size(small, tmp_path):
    assert sweep.sweep(small, tmp_path / 'a', backend='local', chunk=1, progress=False) == \
        sweep.sweep(small, tmp_path / 'b', backend='local', chunk=5, progress=False)


def test_the_default_chunk_is_a_workers_share_of_the_runs_as_far_as_memory_allows(small):
    # 2 s at 1 kHz: 5 traces of 2000 floats, 80 kB a run
    assert sweep_runs.run_bytes(small) == 80_000
    assert sweep_runs.chunk_size(small, 1000, 2) == 500
    assert sweep_runs.chunk_size(small, 1001, 2) == 501
    assert sweep_runs.chunk_size(small, 6) == 6
    # 20 s: 800 kB a run, 512 MiB hold 671 of them
    long = dataclasses.replace(small, duration=20.0)
    assert sweep_runs.chunk_size(long, 1000, 1) == 671
    assert sweep_runs.chunk_size(long, 1000, 2) == 500


def test_the_command_writes_rows_summary_and_figures_and_rerun_prints_its_row(
        tmp_path, capsys):
    path = write(tmp_path, SMALL)
    out = tmp_path / 'out'
    assert sweep.main([str(path), '--out', str(out), '--workers', '0', '--traces-for', '3']) == 0
    rows = sweep.read_rows(out)
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['runs'] == 6 and set(summary['pass_rate']) == {'rms_e1', 'max_u_after_1s'}
    passed = [r['rms_e1'] <= 0.21 and r['max_u_after_1s'] <= 4.0 for r in rows]
    assert summary['pass_rate_joint'] == sum(passed) / 6
    assert summary['metrics']['rms_e1']['worst'] == max(r['rms_e1'] for r in rows)
    assert (out / 'histograms.png').stat().st_size > 10_000
    assert (out / 'scatter.png').stat().st_size > 10_000
    assert json.loads((out / 'run_3' / 'row.json').read_text()) == rows[3]
    capsys.readouterr()
    assert sweep.main([str(path), '--out', str(out), '--rerun', '4']) == 0
    printed = capsys.readouterr().out
    assert f"rms_e1 = {rows[4]['rms_e1']!r}\n" in printed
    assert json.loads((out / 'run_4' / 'row.json').read_text()) == rows[4]
    assert (out / 'run_4' / 'run.png').stat().st_size > 10_000


def test_a_stopped_sweep_keeps_the_rows_it_finished(tmp_path, monkeypatch):
    real = sweep_runs.run_chunk
    calls = []

    def stop_at_the_third_chunk(uset, ids):
        calls.append(ids)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(uset, ids)
    monkeypatch.setattr(sweep_runs, 'run_chunk', stop_at_the_third_chunk)
    out = tmp_path / 'out'
    assert sweep.main([str(write(tmp_path, SMALL)), '--out', str(out), '--backend', 'local',
                       '--chunk', '2', '--no-figures']) == 130
    assert [r['run'] for r in sweep.read_rows(out)] == [0, 1, 2, 3]
    assert json.loads((out / 'summary.json').read_text())['runs'] == 4


def test_a_diverged_run_is_a_row_with_diverged_at_and_the_sweep_goes_on(tmp_path):
    uset = load_uncertainty_set(write(tmp_path, """\
scenario: case1_deadzone
controller: adaptive_nn:default
duration: 1.0
parameters:
  k: {grid: [8.0, 1000.0]}
"""))
    rows = sweep.sweep(uset, tmp_path / 'out', backend='local', progress=False)
    assert [(r['diverged'], r['diverged_at']) for r in rows] == [(False, None), (True, 0.001)]


def test_a_swept_gain_goes_over_the_presets_gains():
    scenario = load_scenario(scenario_path('case1_deadzone'))
    controller = controller_for(scenario, 'adaptive_inverse:inverse', {'alpha': 0.3})
    assert controller.law.gains.alpha == 0.3
    assert controller_for(scenario, 'adaptive_inverse:inverse').law.gains.alpha == 0.12


@pytest.mark.parametrize('entry, expected', [
    ('parameters: {alphx: {uniform: [0.1, 0.2]}}', "unknown parameter 'alphx'"),
    ('parameters: {alpha: {uniform: [0.2, 0.1]}}', "'alpha': uniform = [0.2, 0.1] is an "
     'empty or inverted range'),
    ('parameters: {alpha: {uniform: [0.1, 0.1]}}', 'empty or inverted range'),
    ('parameters: {alpha: {choice: []}}', "'alpha': choice = []: expected a non-empty list"),
    ('parameters: {alpha: {uniform: [0.0, 0.2]}}', "parameter 'alpha' = 0.0 is out of range"),
    ('parameters: {alpha: {grid: [1, 2]}}', "parameter 'alpha' = 1 has the wrong type"),
    ('parameters: {b0: {scale_uniform: [0.5, 1.0e+5]}}', "parameter 'b0' = 200000.0 is out of"),
    ('parameters: {hidden_dynamics: {uniform: [1.0, 5.0]}}', 'needs a float parameter'),
    ('count: 0', "'count' = 0: expected at least 1 run"),
    ('count: many', "'count' = 'many' has the wrong type"),
    ('bars: {rms: 1.0}', "bars: unknown metric 'rms'"),
    ('controller: adaptive_nn:fast', "controller 'adaptive_nn:fast'"),
    ('parameters: {deadzone_lower: {choice: [1.0]}}', "'deadzone_lower' = 1.0 is out of range"),
])
def test_a_bad_sweep_file_ends_with_status_2_and_one_line_naming_file_and_entry(
        tmp_path, capsys, entry, expected):
    path = write(tmp_path, f'scenario: case1_deadzone\n{entry}\n')
    assert sweep.main([str(path), '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith(f'sweep: {path}: ') and expected in err, err


def test_a_run_that_does_not_exist_is_refused_in_one_line(tmp_path, capsys):
    path = write(tmp_path, SMALL)
    assert sweep.main([str(path), '--rerun', '6']) == 2
    assert capsys.readouterr().err == \
        f'sweep: {path}: run 6 does not exist: expected 0 to 5\n'


def test_progress_shows_runs_done_of_total_rate_and_time_left():
    line = sweep.Progress(40).line(10)
    assert line.startswith('sweep: 10/40 runs, ') and ' runs/s, ' in line and 's left' in line
