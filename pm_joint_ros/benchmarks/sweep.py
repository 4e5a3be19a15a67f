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


"""The sweep section: run-steps per second of scalar runs, of a sweep here and on Dask workers.

Today's scalar ``simulate()`` (a study run) and the floor of one run's step (the paper's law's
NN products alone), then a sweep of random dead-zones with the default chunking (a batch per
worker) in this process, on one Dask worker and on a worker per core (there also with the whole
sweeps' 1000 runs), per core, with the parallel speed-up of a pure-Python loop on the same
workers beside it (the machine's ceiling); then scalar and batched runs side by side on one
core for adaptive_inverse and adaptive_nn on the normalized and the physical plant; last, the
shipped sweeps a tune scores its candidates with (NAMED_SWEEPS), whole, on a worker per core,
beside one of their runs alone.
"""
from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path
from typing import Dict, List

import numpy as np

from ..core.scenarios import config_dir, load_scenario, Scenario, scenario_path
from ..core.study_runs import run as study_run
from ..core.sweep_runs import chunk_size, local_cluster, run_chunk, run_dask, run_local
from ..core.uncertainty import Distribution, load_uncertainty_set, UncertaintySet
from ..output.tables import spread_text
from .harness import BenchRun, busy_loop, law_floor_us, repeat, spread, timed

CONTROLLER = 'adaptive_inverse:inverse'
BUSY_LOOP_ITERATIONS = 10_000_000   # per task
# the batched core against scalar runs, per plant form and law
BATCHED_CASES = (('case1_deadzone', 'adaptive_inverse:inverse'),
                 ('case1_deadzone', 'adaptive_nn:default'),
                 ('physical', 'adaptive_inverse:inverse_valve'),
                 ('physical', 'adaptive_nn:default'))
# whole sweeps of config/sweeps/, timed on a worker per core: 1000 runs of 20 s each
NAMED_SWEEPS = ('real_actuator', 'realistic_joint')
# the random dead-zones again as many runs as the whole sweeps, on a worker per core: a batch
# of 1000 / cores per worker (the bench's own runs make one of runs / cores)
LARGE_SWEEP_RUNS = 1000


def random_deadzones(scenario: Scenario, runs: int, seconds: float,
                     controller: str = CONTROLLER) -> UncertaintySet:
    """The study's random dead-zones on ``scenario``, ``runs`` of ``seconds``, as a sweep."""
    ranges = (('deadzone_lower', (-5.0, -1.0)), ('deadzone_upper', (1.0, 6.0)),
              ('slope_lower', (0.5, 1.5)), ('slope_upper', (0.5, 1.5)))
    return UncertaintySet(Path('bench'), scenario, controller, runs, 1, seconds, {},
                          tuple(Distribution(n, 'uniform', r) for n, r in ranges))


def seconds_on(uset: UncertaintySet, client) -> float:
    """Wall seconds of every run of ``uset`` on ``client``, their rows gathered."""
    ids = list(range(uset.count))
    return timed(lambda: [r for c in run_dask(uset, ids, client=client) for r in c])


def batched_rows(repeats: int, runs: int, seconds: float) -> List[Dict[str, object]]:
    """Run-steps per second of a sweep's runs one at a time and as one batch, per case.

    Per BATCHED_CASES: a chunk of one run (the scalar ``simulate`` and its row) and a chunk of
    ``runs`` random dead-zones (``simulate_batch``, B = runs, and their rows), the two
    alternating within each repeat.
    """
    report = []
    for name, controller in BATCHED_CASES:
        scenario = load_scenario(scenario_path(name))
        uset = random_deadzones(scenario, runs, seconds, controller)
        steps = int(round(seconds * scenario.control_rate))
        scalar: List[float] = []
        batched: List[float] = []
        for _ in range(repeats):
            scalar.append(steps / timed(lambda: run_chunk(uset, [0])))
            batched.append(runs * steps / timed(lambda: run_chunk(uset, list(range(runs)))))
        report.append({'scenario': name, 'controller': controller, 'runs': runs,
                       'seconds_per_run': seconds, 'scalar': spread(scalar),
                       'batched': spread(batched),
                       'ratio': float(np.median(batched) / np.median(scalar))})
    return report


def sweep_report(scenario: Scenario, repeats: int, runs: int, seconds: float,
                 quick: bool = False) -> Dict[str, object]:
    """Run-steps per second: scalar simulate(), its floor, the sweep here, on 1 and every core.

    The floor: one run's steps per second if a step were only the paper's law's NN products.
    The sweep in this process runs its runs one by one (scalar, chunks of 1) and with the
    default chunking (one batch, B = runs); on the workers with the default chunking (a batch
    per worker), on those of every core also with LARGE_SWEEP_RUNS runs. Beside them, the
    speed-up of a pure-Python loop (two tasks per core) on the same workers: the machine's
    ceiling; on the workers of every core the NAMED_SWEEPS whole (``named_sweep``). The
    clusters are started (and their workers warmed by one run) before the timing.
    """
    from distributed import Client
    uset = random_deadzones(scenario, runs, seconds)
    steps = int(round(seconds * scenario.control_rate))
    ids = list(range(runs))
    cores = os.cpu_count() or 1
    one_scenario, _ = uset.scenario_of(0)
    report: Dict[str, object] = {
        'runs': runs, 'seconds_per_run': seconds, 'controller': CONTROLLER,
        'cores': cores, 'spin_iterations': BUSY_LOOP_ITERATIONS,
        'scalar_simulate': repeat(lambda: steps / timed(
            lambda: study_run(one_scenario, CONTROLLER, seconds)), repeats),
        'floor': repeat(lambda: 1e6 / law_floor_us(1, steps), repeats),
        'sweep_local': repeat(lambda: (runs // 8) * steps / timed(
            lambda: [r for c in run_local(uset, ids[:runs // 8], 1) for r in c]), 1),
        'sweep_local_batched': repeat(lambda: runs * steps / timed(
            lambda: [r for c in run_local(uset, ids) for r in c]), repeats)}
    loop_seconds: Dict[int, Dict[str, float]] = {}
    for workers in sorted({1, cores}):
        started = time.perf_counter()
        cluster = local_cluster(workers)
        client = Client(cluster)
        try:
            client.gather(client.map(run_chunk, [uset] * workers, [[0]] * workers, pure=False))
            report[f'cluster_start_s_{workers}'] = time.perf_counter() - started
            report[f'chunk_{workers}'] = chunk_size(uset, runs, workers)
            report[f'sweep_workers_{workers}'] = repeat(
                lambda: runs * steps / seconds_on(uset, client), repeats)
            loop_seconds[workers] = repeat(lambda: timed(lambda: client.gather(client.map(
                busy_loop, [BUSY_LOOP_ITERATIONS] * (2 * cores), pure=False))), repeats)
            if workers == cores:
                large = random_deadzones(scenario, LARGE_SWEEP_RUNS // 25 if quick
                                         else LARGE_SWEEP_RUNS, seconds)
                report['large_runs'] = large.count
                report['large_chunk'] = chunk_size(large, large.count, workers)
                report['sweep_workers_large'] = repeat(
                    lambda: large.count * steps / seconds_on(large, client), repeats)
                report['named'] = [named_sweep(name, client, cores, quick)
                                   for name in NAMED_SWEEPS]
        finally:
            client.close()
            cluster.close()
    report['spin_s_1'], report[f'spin_s_{cores}'] = loop_seconds[1], loop_seconds[cores]
    report['spin_speedup'] = loop_seconds[1]['median'] / loop_seconds[cores]['median']
    report['sweep_speedup'] = report[f'sweep_workers_{cores}']['median'] \
        / report['sweep_workers_1']['median']
    report['batched'] = batched_rows(repeats, min(runs, 100), seconds)
    return report


def named_sweep(name: str, client, cores: int, quick: bool) -> Dict[str, object]:
    """One whole sweep of config/sweeps/NAME.yaml on ``client`` (once) beside one run of it alone.

    ``quick``: its first 40 runs of 2 s. Run-steps per second per core count every step of the
    runs asked, the rows' drawing, building and metrics included, the cluster's start not.
    """
    uset = load_uncertainty_set(config_dir() / 'sweeps' / f'{name}.yaml')
    if quick:
        uset = dataclasses.replace(uset, count=40, duration=2.0)
    steps = int(round(uset.duration * uset.scenario.control_rate))
    seconds = seconds_on(uset, client)
    return {'sweep': name, 'runs': uset.count, 'seconds_per_run': uset.duration,
            'controller': uset.controller, 'scenario': uset.scenario.name, 'workers': cores,
            'wall_s': seconds, 'per_core': uset.count * steps / seconds / cores,
            'one_run_alone': steps / timed(lambda: run_chunk(uset, [0]))}


def measure(run: BenchRun) -> Dict[str, object]:
    return sweep_report(run.scenario, run.slow_repeats, 16 if run.quick else 400,
                        run.seconds / 5, run.quick)


def table(s: Dict[str, object]) -> List[str]:
    cores = s['cores']
    one = s['scalar_simulate']['median']
    rows = [('scalar simulate(), one run', s['scalar_simulate'], 1),
            ("floor: one run's step as the paper's law's NN products alone", s['floor'], 1),
            (f"sweep, this process, one by one ({s['runs'] // 8} runs)", s['sweep_local'], 1),
            (f"sweep, this process, default chunking (B = {s['runs']})",
             s['sweep_local_batched'], 1),
            (f"sweep, 1 Dask worker, default chunking (B = {s['chunk_1']})",
             s['sweep_workers_1'], 1),
            (f"sweep, {cores} Dask workers, default chunking (B = {s[f'chunk_{cores}']})",
             s[f'sweep_workers_{cores}'], cores),
            (f"the same, {s['large_runs']} runs (B = {s['large_chunk']})",
             s['sweep_workers_large'], cores)]
    lines = [f"| {s['runs']} runs of {s['seconds_per_run']:g} s, {s['controller']} | "
             'run-steps per s | per core | x scalar |', '|---|---|---|---|']
    lines += [f"| {label} | {spread_text(v)} | {v['median'] / n:.3g} | {v['median'] / one:.2f} |"
              for label, v, n in rows]
    lines += ['', '| parallel speed-up, 1 -> %d workers | x |' % cores, '|---|---|',
              f"| the sweep | {s['sweep_speedup']:.2f} |",
              f"| a pure-Python loop (the ceiling) | {s['spin_speedup']:.2f} |", '']
    lines += ['| one core, scalar and batched side by side | runs | run-steps per s, scalar | '
              'batched | x |', '|---|---|---|---|---|']
    lines += [f"| {b['scenario']}, {b['controller']} | {b['runs']} of {b['seconds_per_run']:g} s"
              f" | {spread_text(b['scalar'])} | {spread_text(b['batched'])} | {b['ratio']:.2f} |"
              for b in s['batched']]
    lines += ['', f'| whole sweeps, {cores} Dask workers | runs | wall s | run-steps per s per '
              'core | one run alone | x |', '|---|---|---|---|---|---|']
    lines += [f"| {n['sweep']} ({n['scenario']}, {n['controller']}) | {n['runs']} of "
              f"{n['seconds_per_run']:g} s | {n['wall_s']:.1f} | {n['per_core']:.3g} | "
              f"{n['one_run_alone']:.3g} | {n['per_core'] / n['one_run_alone']:.1f} |"
              for n in s['named']]
    return lines + ['']
