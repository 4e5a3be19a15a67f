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

"""A sweep's runs: one row per run, chunks of runs on a backend, and the summary of the rows.

Each run is the study's run (``study_runs.run``) of the run's scenario and returns its row
alone (no trace), so a sweep's memory stays flat: the rows are all it keeps. Chunks of runs go
to a backend: ``run_local`` in this process, or ``run_dask`` on Dask's ``distributed``, a
``LocalCluster`` of worker processes or a running scheduler. A worker that dies loses nothing:
the scheduler runs its chunk again elsewhere. Rows do not depend on the backend (the values
of a run come from its own generator, ``uncertainty.py``).
"""
from __future__ import annotations

import contextlib
import logging
import math
import os
from typing import (Any, Callable, Dict, Hashable, Iterator, List, Optional, Sequence, Tuple,
                    TypeVar)

import numpy as np

from .batch.simulation import BATCH_KEYS, batch_key, simulate_batch
from .parameters import build_plant, build_reference
from .scenarios import Scenario
from .simulation import SimulationResult
from .study_runs import ROW_KEYS, controller_for, row, run
from .uncertainty import BAR_METRICS, UncertaintySet

Row = Dict[str, object]
RunOf = Tuple[UncertaintySet, int]     # a run: its set and its id in the set
T = TypeVar('T')
SWEEP_KEYS = ('run', 'sweep_seed', 'draw')
# a batch's traces (BATCH_KEYS, one float per run and step) may take this much memory: it caps
# the default chunk, a worker's share of the runs (a worker holds one batch at a time)
BATCH_BYTES = 512 * 2**20
PERCENTILES = (5, 50, 95)
LOW_IS_WORSE = ('corr_udl_eta',)      # the compensator's correlation: the lower, the worse
WORST_RUNS = 10                       # failing runs listed in the summary, the worst first


def columns(uset: UncertaintySet) -> Tuple[str, ...]:
    """A sweep row's keys: run, seed, draw, the sampled values, then the study's row."""
    return SWEEP_KEYS + tuple(n for n in uset.names if n not in ROW_KEYS) + ROW_KEYS


def run_one(uset: UncertaintySet, run_id: int) -> Tuple[Row, SimulationResult]:
    """Run ``run_id`` of the sweep: its row and the result with its trace."""
    scenario, overrides = uset.scenario_of(run_id)
    result = run(scenario, uset.controller, uset.duration, overrides=overrides)
    return _sweep_row(uset, run_id, scenario, result), result


def _sweep_row(uset: UncertaintySet, run_id: int, scenario: Scenario,
               result: SimulationResult) -> Row:
    study_row = row(scenario, uset.controller, scenario.control_rate, uset.duration, result)
    values = {'run': run_id, 'sweep_seed': uset.seed, 'draw': uset.draw_of(run_id),
              **uset.values(run_id), **study_row}
    return {key: values[key] for key in columns(uset)}


def run_chunk(uset: UncertaintySet, run_ids: Sequence[int], batched: bool = True) -> List[Row]:
    """The rows of some runs: a backend's task."""
    return rows_of([(uset, i) for i in run_ids], batched)


def rows_of(runs: Sequence[RunOf], batched: bool = True) -> List[Row]:
    """The rows of runs ``(set, run id)``, of one set or of several (a tune's candidates).

    The runs of one duration and batch key (``batch.batch_key``: control period, plant form,
    law, network and observer sizes) go through ``simulate_batch`` together, bit-identical to
    their scalar runs; a run alone in its key, or one the batched core cannot take, runs by
    itself.
    """
    if not batched or len(runs) < 2:
        return [run_one(uset, i)[0] for uset, i in runs]
    drawn = [uset.scenario_of(i) for uset, i in runs]
    setups = [build_plant(s.plant) for s, _ in drawn]
    controllers = [controller_for(s, uset.controller, o)
                   for (s, o), (uset, _) in zip(drawn, runs)]
    groups: Dict[Hashable, List[int]] = {}
    for j, ((scenario, _), setup, controller) in enumerate(zip(drawn, setups, controllers)):
        key = batch_key(setup, controller, scenario.control_rate)
        groups.setdefault(('alone', j) if key is None else (runs[j][0].duration, key),
                          []).append(j)
    rows: Dict[int, Row] = {}
    for members in groups.values():
        if len(members) < 2:
            rows.update((j, run_one(*runs[j])[0]) for j in members)
            continue
        results = simulate_batch([setups[j] for j in members],
                                 [controllers[j] for j in members],
                                 [build_reference(drawn[j][0].controller) for j in members],
                                 drawn[members[0]][0].control_rate, runs[members[0]][0].duration)
        rows.update((j, _sweep_row(runs[j][0], runs[j][1], drawn[j][0], result))
                    for j, result in zip(members, results))
    return [rows[j] for j in range(len(runs))]


def run_bytes(uset: UncertaintySet) -> int:
    """What one run of ``uset`` adds to a batch: its traces, a float per BATCH_KEYS and step."""
    steps = max(1, round(uset.duration * uset.scenario.control_rate))
    return 8 * len(BATCH_KEYS) * steps


def chunk_size(uset: UncertaintySet, runs: int, workers: int = 1) -> int:
    """The default runs per task: ``runs`` in one batch per worker, as BATCH_BYTES allows.

    A batch's step costs about the same whatever its size (numpy calls over arrays of B runs),
    so the fewer the batches the faster the sweep.
    """
    share = math.ceil(runs / max(1, workers))
    return max(1, min(share, BATCH_BYTES // run_bytes(uset)))


def chunks(run_ids: Sequence[T], size: int) -> List[List[T]]:
    """``run_ids`` (or any runs) in consecutive chunks of at most ``size``."""
    return [list(run_ids[k:k + size]) for k in range(0, len(run_ids), size)]


def run_local(uset: UncertaintySet, run_ids: Sequence[int],
              size: Optional[int] = None) -> Iterator[List[Row]]:
    """Each chunk's rows in turn, run in this process (chunks of ``chunk_size`` by default)."""
    for ids in chunks(run_ids, size or chunk_size(uset, len(run_ids))):
        yield run_chunk(uset, ids)


def local_cluster(workers: Optional[int] = None):
    """A Dask ``LocalCluster`` of ``workers`` processes (default: the cores), one thread each.

    The workers' statistical profiler is off: it samples the running task every 10 ms, taking
    the GIL from it, for a dashboard the sweep does not open. Nor do they get Dask's
    ``MALLOC_TRIM_THRESHOLD_`` of 64 KiB (glibc's default instead, or the user's own): with it,
    freeing a batched step's arrays of (B, n) gives their pages back to the system each time and
    the next step takes them again, 20 % of a batch's time (docs/benchmarks.md).
    """
    import dask
    from distributed import LocalCluster
    with dask.config.set({'distributed.worker.profile.enabled': False,
                          'distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_': None}):
        return LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                            processes=True, dashboard_address=None,
                            silence_logs=logging.ERROR)


@contextlib.contextmanager
def dask_client(workers: Optional[int] = None, scheduler: Optional[str] = None,
                client: Any = None) -> Iterator[Any]:
    """``client``, or a client of ``scheduler``, or of a LocalCluster of ``workers`` processes.

    What it starts (a client, a LocalCluster) it closes at the end.
    """
    from distributed import Client
    if client is not None:
        yield client
        return
    cluster = None if scheduler else local_cluster(workers)
    own = Client(scheduler) if scheduler else Client(cluster)
    try:
        yield own
    finally:
        own.close()
        if cluster is not None:
            cluster.close()


def run_dask(uset: UncertaintySet, run_ids: Sequence[int], size: Optional[int] = None,
             workers: Optional[int] = None, scheduler: Optional[str] = None,
             client: Any = None,
             on_client: Optional[Callable[[Any], None]] = None) -> Iterator[List[Row]]:
    """Each chunk's rows as it completes, on Dask: ``client``, ``scheduler`` or a LocalCluster.

    Without ``client`` nor ``scheduler`` a LocalCluster of ``workers`` processes is started and
    closed at the end; ``on_client`` is called with the client once the chunks are submitted.
    Without ``size``, ``chunk_size`` for the client's worker threads. Stopping the iteration
    (Ctrl-C) cancels the chunks not finished.
    """
    from distributed import as_completed
    with dask_client(workers, scheduler, client) as client:
        size = size or chunk_size(uset, len(run_ids), sum(client.nthreads().values()))
        futures = [client.submit(run_chunk, uset, ids, pure=False)
                   for ids in chunks(run_ids, size)]
        try:
            if on_client is not None:
                on_client(client)
            for future in as_completed(futures):
                yield future.result()
                future.release()
        finally:
            client.cancel([f for f in futures if not f.done()])


def passes(r: Row, bars: Dict[str, float]) -> Dict[str, bool]:
    """Whether the run is within each bar (a missing metric, as after divergence, is not)."""
    return {metric: r[metric] is not None and r[metric] <= bound
            for metric, bound in bars.items()}


def failed(r: Row, bars: Dict[str, float]) -> bool:
    """A run fails if it diverged or is outside any bar."""
    return bool(r['diverged']) or not all(passes(r, bars).values())


def excess(r: Row, bars: Dict[str, float]) -> float:
    """How far outside its bars a run is: the largest metric / bound (inf if diverged)."""
    if r['diverged']:
        return math.inf
    ratios = [math.inf if r[m] is None else r[m] / b if b > 0 else
              (math.inf if r[m] > b else 0.0) for m, b in bars.items()]
    return max(ratios, default=0.0)


def summarize(uset: UncertaintySet, rows: Sequence[Row]) -> Dict[str, object]:
    """Pass rates per bar and jointly, worst case and percentiles per metric, the worst runs."""
    rows = sorted(rows, key=lambda r: r['run'])
    n = len(rows)
    bars = uset.bars
    verdicts = [passes(r, bars) for r in rows]
    summary: Dict[str, object] = {
        'sweep': str(uset.path), 'scenario': uset.scenario.name, 'controller': uset.controller,
        'runs': n, 'runs_declared': uset.runs, 'seed': uset.seed, 'duration': uset.duration,
        'bars': bars,
        'pass_rate': {m: sum(v[m] for v in verdicts) / n if n else None for m in bars},
        'diverged': [r['run'] for r in rows if r['diverged']]}
    joint = [not failed(r, bars) for r in rows]
    summary['pass_rate_joint'] = sum(joint) / n if n else None
    summary['passed'] = sum(joint)
    worst = sorted((r for r in rows if failed(r, bars)), key=lambda r: -excess(r, bars))
    summary['worst_runs'] = [r['run'] for r in worst[:WORST_RUNS]]
    metrics: Dict[str, object] = {}
    for key in BAR_METRICS:
        known = [(r[key], r['run']) for r in rows if r[key] is not None]
        entry: Dict[str, object] = {'missing': n - len(known)}
        if known:
            values = np.array([v for v, _ in known], dtype=float)
            pick = min if key in LOW_IS_WORSE else max
            value, run_id = pick(known, key=lambda x: x[0])
            entry.update({'worst': value, 'worst_run': run_id,
                          **{f'p{p}': float(np.percentile(values, p)) for p in PERCENTILES}})
        metrics[key] = entry
    summary['metrics'] = metrics
    return summary
