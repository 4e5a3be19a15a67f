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

"""Sweep (no ROS): a scenario's runs over a declared uncertainty set, on all cores or a cluster.

    sweep SWEEP.yaml [--out DIR] [--workers N] [--scheduler ADDR] [--backend dask|local]
          [--chunk RUNS] [--rerun ID] [--traces-for ID ...] [--metric NAME] [--over P [Q]]

The sweep file (docs/sweeps.md) names a scenario, a controller, a count, a seed, bars and the
distributions of any plant or controller parameters. Chunks of runs go to Dask's distributed:
a LocalCluster of worker processes (one per core, or ``--workers N``), or a running scheduler
(``--scheduler tcp://HOST:8786``, whose workers have this package installed); ``--workers 0``
or ``--backend local`` runs them in this process. The rows do not depend on the backend.

Writes to DIR ``rows.jsonl`` and ``rows.csv`` (one row per run: run id, seed, draw, the sampled
values and the study's row of metrics; appended as chunks finish, sorted by run at the end),
``summary.json`` (pass rates per bar and jointly, worst case and percentiles per metric, the
worst runs), ``histograms.png`` and ``scatter.png`` (``--metric`` over the two parameters of
``--over``; default the first bar's metric over the first two parameters; failures marked).
Ctrl-C keeps the rows finished. ``--rerun ID`` re-runs one run with its trace and figure into
DIR/run_ID/ and prints its metrics (the same as its row); ``--traces-for`` does so for several
runs after the sweep.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, TextIO

import numpy as np

from .core.parameters import ParameterError
from .core.run_samples import RUN_TRACE_KEYS
from .core.sweep_runs import (Row, columns, failed, run_dask, run_local, run_one,
                              summarize)
from .core.uncertainty import BAR_METRICS, UncertaintySet, load_uncertainty_set
from .output.tables import markdown_table

ROWS_JSONL = 'rows.jsonl'
ROWS_CSV = 'rows.csv'
SUMMARY = 'summary.json'


class Progress:
    """Runs done of total, runs per second and time left, on stderr (one line on a terminal)."""

    def __init__(self, total: int, stream: TextIO = sys.stderr, every: float = 10.0) -> None:
        self.total, self.stream, self.every = total, stream, every
        self.started = time.perf_counter()
        self.shown = -math.inf
        self.terminal = stream.isatty()

    def line(self, done: int) -> str:
        elapsed = time.perf_counter() - self.started
        rate = done / elapsed if elapsed > 0 else 0.0
        left = (self.total - done) / rate if rate > 0 else math.inf
        left_text = f'{left:.0f} s left' if math.isfinite(left) else 'time left unknown'
        return f'sweep: {done}/{self.total} runs, {rate:.2f} runs/s, {left_text}'

    def update(self, done: int) -> None:
        now = time.perf_counter()
        if self.terminal:
            self.stream.write('\r' + self.line(done).ljust(60))
            if done == self.total:
                self.stream.write('\n')
        elif done == self.total or now - self.shown >= self.every:
            self.stream.write(self.line(done) + '\n')
        else:
            return
        self.shown = now
        self.stream.flush()


class RowFiles:
    """rows.jsonl and rows.csv, appended as rows come so that a stopped sweep keeps them."""

    def __init__(self, out: Path, keys: Sequence[str]) -> None:
        out.mkdir(parents=True, exist_ok=True)
        self.out, self.keys = out, tuple(keys)
        self.jsonl = (out / ROWS_JSONL).open('w')
        self.csv_file = (out / ROWS_CSV).open('w', newline='')
        self.csv = csv.DictWriter(self.csv_file, fieldnames=self.keys)
        self.csv.writeheader()

    def append(self, rows: Sequence[Row]) -> None:
        for r in rows:
            self.jsonl.write(json.dumps(r) + '\n')
            self.csv.writerow(r)
        self.jsonl.flush()
        self.csv_file.flush()

    def finish(self, rows: Sequence[Row]) -> None:
        """Close the files, rewritten with ``rows`` in the order of their run ids."""
        self.jsonl.close()
        self.csv_file.close()
        ordered = sorted(rows, key=lambda r: r['run'])
        (self.out / ROWS_JSONL).write_text(''.join(json.dumps(r) + '\n' for r in ordered))
        with (self.out / ROWS_CSV).open('w', newline='') as f:
            writer = csv.DictWriter(f, fieldnames=self.keys)
            writer.writeheader()
            writer.writerows(ordered)


def read_rows(out: Path) -> List[Row]:
    """The rows of a sweep's folder (rows.jsonl)."""
    return [json.loads(line) for line in (out / ROWS_JSONL).read_text().splitlines() if line]


def sweep(uset: UncertaintySet, out: Path, backend: str = 'dask', workers: Optional[int] = None,
          scheduler: Optional[str] = None, chunk: Optional[int] = None, progress: bool = True,
          **dask_options) -> List[Row]:
    """Run every run of ``uset``, writing the rows as they come; the rows, by run id.

    On KeyboardInterrupt the finished rows are written (sorted) and the interrupt goes on.
    """
    ids = list(range(uset.runs))
    files = RowFiles(out, columns(uset))
    meter = Progress(len(ids)) if progress else None
    rows: List[Row] = []
    chunks = run_local(uset, ids, chunk) if backend == 'local' else \
        run_dask(uset, ids, chunk, workers, scheduler, **dask_options)
    try:
        for finished in chunks:
            files.append(finished)
            rows += finished
            if meter is not None:
                meter.update(len(rows))
    finally:
        chunks.close()          # a Dask backend cancels what is left and closes its cluster
        files.finish(rows)
    return sorted(rows, key=lambda r: r['run'])


def rerun(uset: UncertaintySet, run_id: int, out: Path, figures: bool = True) -> Row:
    """Run ``run_id`` again with its trace: DIR/run_ID/ with row.json, traces.npz, run.png."""
    r, result = run_one(uset, run_id)
    folder = out / f'run_{run_id}'
    folder.mkdir(parents=True, exist_ok=True)
    (folder / 'row.json').write_text(json.dumps(r, indent=2) + '\n')
    np.savez_compressed(folder / 'traces.npz',
                        **{key: result.trace[key] for key in RUN_TRACE_KEYS})
    if figures:
        from .output.figures import run_figure
        run_figure(result.trace, f'{uset.path.stem}: run {run_id} ({r["scenario"]}, '
                   f'{r["controller"]})', folder / 'run.png')
    return r


def summary_text(summary: Dict[str, object]) -> str:
    """Pass rates, then worst and percentiles of every metric, as Markdown tables."""
    rates = summary['pass_rate']
    head = markdown_table(('bar', 'bound', 'pass rate'), 1, [
        [m, summary['bars'][m], rates[m]] for m in rates]
        + [['all bars, not diverged', None, summary['pass_rate_joint']]])
    metrics = summary['metrics']
    table = markdown_table(('metric', 'p5', 'p50', 'p95', 'worst', 'worst run', 'missing'), 1, [
        [k, m.get('p5'), m.get('p50'), m.get('p95'), m.get('worst'), m.get('worst_run'),
         m['missing']] for k, m in metrics.items()])
    return f"{head}\n\n{table}\n\nworst runs: {summary['worst_runs']}"


def row_text(r: Row) -> str:
    """One run's row as 'key = value' lines: sampled values and metrics."""
    return '\n'.join(f'{k} = {v!r}' for k, v in r.items())


def write_results(uset: UncertaintySet, rows: List[Row], out: Path, figures: bool,
                  metric: Optional[str], over: Optional[Sequence[str]]) -> Dict[str, object]:
    """summary.json and the figures of the rows."""
    summary = summarize(uset, rows)
    (out / SUMMARY).write_text(json.dumps(summary, indent=2) + '\n')
    if figures and rows:
        from .output.sweep_figures import sweep_figures
        swept = list(over or [n for n in uset.names if len({str(r[n]) for r in rows}) > 1][:2])
        sweep_figures(rows, BAR_METRICS, uset.bars, metric or next(iter(uset.bars), 'rms_e1_ss'),
                      swept, [failed(r, uset.bars) for r in rows],
                      f'{uset.path.stem}: {uset.scenario.name}, {uset.controller}', out)
    return summary


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='sweep', description=__doc__.split('\n')[0])
    parser.add_argument('file', type=Path, metavar='SWEEP.yaml', help='the sweep file')
    parser.add_argument('--out', type=Path, default=None,
                        help='output folder (default: sweep_out/STEM)')
    parser.add_argument('--workers', type=int, default=None,
                        help=f'worker processes (default: the cores, {os.cpu_count()}); 0 runs '
                        'in this process')
    parser.add_argument('--scheduler', default=None, metavar='ADDR',
                        help='a running Dask scheduler, e.g. tcp://HOST:8786')
    parser.add_argument('--backend', choices=('dask', 'local'), default='dask')
    parser.add_argument('--chunk', type=int, default=None,
                        help="runs per task (default: a worker's share of the runs in one "
                        'batch, as memory allows)')
    parser.add_argument('--rerun', type=int, default=None, metavar='ID',
                        help='re-run one run with its trace and figure, print its metrics')
    parser.add_argument('--traces-for', type=int, nargs='+', default=[], metavar='ID',
                        help='after the sweep, re-run these runs with traces and figures')
    parser.add_argument('--metric', choices=BAR_METRICS, default=None,
                        help="scatter.png's metric (default: the first bar's)")
    parser.add_argument('--over', nargs='+', default=None, metavar='PARAMETER',
                        help="scatter.png's one or two parameters (default: the first two)")
    parser.add_argument('--no-figures', action='store_true', help='skip the PNG figures')
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 0 or args.chunk is not None and args.chunk < 1:
        parser.error('--workers takes N >= 0 and --chunk RUNS >= 1')
    try:
        uset = load_uncertainty_set(args.file)
        for run_id in ([args.rerun] if args.rerun is not None else []) + args.traces_for:
            uset.values(run_id)      # refuses a run that does not exist
        unknown = [n for n in args.over or [] if n not in uset.names]
        if unknown or len(args.over or []) > 2:
            raise ParameterError(f"{args.file}: --over '{(unknown or args.over)[0]}': expected "
                                 f"one or two of the swept parameters {', '.join(uset.names)}")
        uset.check_runs()
    except ParameterError as err:
        print(f'sweep: {err}', file=sys.stderr)
        return 2
    out = args.out or Path('sweep_out') / args.file.stem
    if args.rerun is not None:
        r = rerun(uset, args.rerun, out, not args.no_figures)
        print(row_text(r))
        print(f'wrote {out / f"run_{args.rerun}"}/')
        return 0
    backend = 'local' if args.workers == 0 else args.backend
    where = 'this process' if backend == 'local' else args.scheduler or \
        f'a LocalCluster of {args.workers or os.cpu_count()} worker processes'
    chunking = f'chunks of {args.chunk}' if args.chunk else 'a batch per worker'
    print(f'sweep: {uset.runs} runs of {uset.duration:g} s, {uset.scenario.name} x '
          f'{uset.controller}, {chunking} on {where}', file=sys.stderr)
    started = time.perf_counter()
    interrupted = False
    try:
        rows = sweep(uset, out, backend, args.workers, args.scheduler, args.chunk)
    except KeyboardInterrupt:
        interrupted = True
        rows = read_rows(out)
        print(f'\nsweep: stopped; {len(rows)} of {uset.runs} runs kept', file=sys.stderr)
    wall = time.perf_counter() - started
    summary = write_results(uset, rows, out, not args.no_figures, args.metric, args.over)
    print(summary_text(summary))
    for run_id in [] if interrupted else args.traces_for:
        rerun(uset, run_id, out, not args.no_figures)
    print(f'{len(rows)} runs in {wall:.1f} s; wrote {out / ROWS_JSONL}, {out / ROWS_CSV}, '
          f'{out / SUMMARY}' + ('' if args.no_figures else ' and figures')
          + (f', run_ID/ of {args.traces_for}' if args.traces_for and not interrupted else ''))
    return 130 if interrupted else 0


if __name__ == '__main__':
    sys.exit(main())
