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

"""Plot command: the paper's figures and the metrics of recorded runs or of a study.

    plot RUN_DIR_OR_BAG [RUN_DIR_OR_BAG ...] [--out DIR] [--format png|svg|pdf]

Each argument is a bag (its folder or its .mcap / .db3 file), a run folder written by
``sil --record`` (the bag inside it is used), or the output folder of ``study`` (its
``traces.npz`` and ``study.json``). Per run: one figure in the manner of the paper's Figs. 2-9
(tracking, tracking error with a zoomed inset, y2, actuator input and output). For several
bags, each quantity overlaid, one line per run; for a study, the same per scenario, one line per
controller. The metrics go to ``metrics.json`` (one object, or a list for several): for a bag
computed from it by the same code as the live ones, for a study the study's own. A path that is
no bag, or a bag without the needed topics, ends the command with status 2 and one line on
stderr.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .core.run_samples import RUN_TRACE_KEYS, STUDY_TRACES
from .output.figures import file_stem, overlay_figure, run_figure
from .ros.bag import BagError, BagRun, find_bag, read_run

Runs = Dict[str, Tuple[Dict[str, object], Dict[str, np.ndarray]]]   # name -> (row, trace)

FORMATS = ('png', 'svg', 'pdf')
OVERLAYS = (('y1', r'$y_1 = \theta$ (rad)', 'position'), ('e1', r'$e_1$ (rad)', 'tracking error'),
            ('y2', r'$y_2$ (rad/s)', 'velocity'), ('u', 'u (V)', 'actuator input'),
            ('v', 'V = D(u) (V)', 'actuator output'))


def run_row(run: BagRun) -> Dict[str, object]:
    """The run's metrics row (docs/design.md §5), named as the run folder's metrics.json says."""
    samples = run.collector.samples
    n = samples.instants()
    stamps = np.array([stamp for stamp, _, _ in samples.references[:n]])
    rate = 1e9 / float(np.median(np.diff(stamps))) if n > 1 else None
    identity: Dict[str, object] = {'scenario': run.path.parent.name, 'controller': None,
                                   'control_rate': rate, 'duration': n / rate if rate else 0.0}
    live = run.path.parent / 'metrics.json'
    if live.is_file():
        identity.update({k: v for k, v in json.loads(live.read_text()).items()
                         if k in ('scenario', 'controller')})
    return {**identity, **samples.metrics()}


def label(row: Mapping[str, object]) -> str:
    return ': '.join(str(row[k]) for k in ('scenario', 'controller') if row[k] is not None)


def bag_runs(paths: Sequence[Path]) -> Runs:
    """Each bag's run, named after its scenario and controller (and its path if that repeats)."""
    runs: Runs = {}
    for path in paths:
        run = read_run(find_bag(path))
        row = run_row(run)
        trace = run.collector.samples.trace()
        if not trace['t'].size:
            raise BagError(f'{run.path}: no complete control instant in the bag')
        name = label(row)
        runs[f'{name} ({run.path})' if name in runs else name] = (row, trace)
    return runs


def study_runs(path: Path) -> Dict[str, Runs]:
    """The runs of a study's output folder, per scenario, named by controller."""
    if not (path / STUDY_TRACES).is_file():
        raise BagError(f'{path}: a study folder without {STUDY_TRACES} (run study again)')
    per_scenario: Dict[str, Runs] = {}
    with np.load(path / STUDY_TRACES) as data:
        for row in json.loads((path / 'study.json').read_text()):
            run = f"{row['scenario']}/{row['controller']}"
            if f'{run}/t' not in data:
                raise BagError(f'{path}: no trace of {run} in {STUDY_TRACES}')
            trace = {key: data[f'{run}/{key}'] for key in RUN_TRACE_KEYS}
            per_scenario.setdefault(str(row['scenario']), {})[str(row['controller'])] = \
                (row, trace)
    return per_scenario


def draw_overlays(runs: Runs, title: str, prefix: Path, fmt: str) -> List[Path]:
    """Each quantity of OVERLAYS for several runs, one line per run; titled 'QUANTITY title'."""
    traces = {name: trace for name, (_, trace) in runs.items()}
    return [overlay_figure(traces, key, axis, f'{what} {title}', Path(f'{prefix}{key}.{fmt}'))
            for key, axis, what in OVERLAYS]


def plot(paths: Sequence[Path], out: Path, fmt: str = 'png') -> List[Path]:
    """Figures and metrics.json of the runs in ``paths``; returns the files written."""
    studies = [p for p in paths if (p / 'study.json').is_file()]
    bags = bag_runs([p for p in paths if p not in studies])
    scenarios = [per_scenario for p in studies for per_scenario in study_runs(p).items()]
    out.mkdir(parents=True, exist_ok=True)
    written = [run_figure(trace, name, out / f'{file_stem(name)}.{fmt}')
               for name, (_, trace) in bags.items()]
    if len(bags) > 1:
        written += draw_overlays(bags, 'per run', out / 'overlay_', fmt)
    rows = [row for row, _ in bags.values()]
    for scenario, runs in scenarios:
        written += [run_figure(trace, f'{scenario}: {name}',
                               out / f'{file_stem(scenario)}_{file_stem(name)}.{fmt}')
                    for name, (_, trace) in runs.items()]
        if len(runs) > 1:
            written += draw_overlays(runs, f'per controller, {scenario}',
                                     out / f'{file_stem(scenario)}_overlay_', fmt)
        rows += [row for row, _ in runs.values()]
    metrics = out / 'metrics.json'
    metrics.write_text(json.dumps(rows[0] if len(rows) == 1 else rows, indent=2) + '\n')
    return written + [metrics]


def main(args: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='plot', description=__doc__.split('\n')[0])
    parser.add_argument('runs', nargs='+', type=Path, metavar='RUN_DIR_OR_BAG',
                        help='bag, run folder of sil --record, or output folder of study')
    parser.add_argument('--out', type=Path, default=Path('plots'),
                        help='folder for figures and metrics.json (default: plots)')
    parser.add_argument('--format', choices=FORMATS, default='png', help='image format')
    parsed = parser.parse_args(args)
    try:
        written = plot(parsed.runs, parsed.out, parsed.format)
    except BagError as err:
        print(f'plot: {err}', file=sys.stderr)
        return 2
    print(f"wrote {len(written)} files to {parsed.out}: {', '.join(p.name for p in written)}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
