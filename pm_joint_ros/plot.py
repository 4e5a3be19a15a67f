"""Plot command: the paper's figures and the SPEC §5 metrics of recorded runs.

    plot RUN_DIR_OR_BAG [RUN_DIR_OR_BAG ...] [--out DIR] [--format png|svg|pdf]

Each argument is a bag (its folder or its .mcap / .db3 file) or a run folder written by
``sil --record`` (the bag inside it is used). Per run: one figure in the manner of the paper's
Figs. 2-9 (tracking, tracking error with a zoomed inset, y2, actuator input and output); for
several runs also each quantity overlaid, one line per run. The metrics, computed from the bag
by the same code as the live ones, go to ``metrics.json`` (one object, or a list for several).
A path that is no bag, or a bag without the needed topics, ends the command with status 2 and
one line on stderr.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

from .bag import BagError, BagRun, read_run
from .figures import overlay_figure, run_figure

FORMATS = ('png', 'svg', 'pdf')
OVERLAYS = (('y1', r'$y_1 = \theta$ (rad)', 'position'), ('e1', r'$e_1$ (rad)', 'tracking error'),
            ('y2', r'$y_2$ (rad/s)', 'velocity'), ('u', 'u (V)', 'actuator input'),
            ('v', 'V = D(u) (V)', 'actuator output'))


def find_bag(path: Path) -> Path:
    """The bag a plot argument names: itself, or the one bag folder inside a run folder."""
    if path.is_file() or (path / 'metadata.yaml').is_file():
        return path
    if path.is_dir():
        bags = sorted(p.parent for p in path.glob('*/metadata.yaml'))
        if len(bags) == 1:
            return bags[0]
        if bags:
            raise BagError(f"{path}: {len(bags)} bags in it ({', '.join(b.name for b in bags)});"
                           ' name one')
        raise BagError(f'{path}: no bag in it (record the run with sil --record)')
    raise BagError(f'{path}: no such file or folder')


def run_row(run: BagRun) -> Dict[str, object]:
    """The run's metrics row (SPEC §5), named after the run folder's metrics.json if there."""
    samples = run.collector.samples
    n = samples.instants()
    stamps = np.array([stamp for stamp, _, _ in samples.references[:n]])
    rate = 1e9 / float(np.median(np.diff(stamps))) if n > 1 else float('nan')
    identity: Dict[str, object] = {'scenario': run.path.parent.name, 'controller': None,
                                   'control_rate': rate, 'duration': n / rate}
    live = run.path.parent / 'metrics.json'
    if live.is_file():
        identity.update({k: v for k, v in json.loads(live.read_text()).items()
                         if k in ('scenario', 'controller')})
    return {**identity, **samples.metrics()}


def label(row: Mapping[str, object]) -> str:
    return ': '.join(str(row[k]) for k in ('scenario', 'controller') if row[k] is not None)


def draw_overlays(traces: Mapping[str, Mapping[str, np.ndarray]], out: Path,
                  fmt: str) -> List[Path]:
    """Each quantity of OVERLAYS for several runs, one line per run."""
    return [overlay_figure(traces, key, axis, f'{what} per run', out / f'overlay_{key}.{fmt}')
            for key, axis, what in OVERLAYS]


def file_stem(text: str) -> str:
    return ''.join(c if c.isalnum() or c in '-_.' else '_' for c in text).strip('_') or 'run'


def plot(paths: Sequence[Path], out: Path, fmt: str = 'png') -> List[Path]:
    """Figures and metrics.json of the runs in ``paths``; returns the files written."""
    runs = [read_run(find_bag(p)) for p in paths]
    rows, traces = [], {}
    for run in runs:
        row = run_row(run)
        trace = run.collector.samples.trace()
        if not trace['t'].size:
            raise BagError(f'{run.path}: no complete control instant in the bag')
        name = label(row)
        if name in traces:
            name = f'{name} ({run.path})'
        rows.append(row)
        traces[name] = trace
    out.mkdir(parents=True, exist_ok=True)
    written = [run_figure(trace, name, out / f'{file_stem(name)}.{fmt}')
               for name, trace in traces.items()]
    if len(traces) > 1:
        written += draw_overlays(traces, out, fmt)
    metrics = out / 'metrics.json'
    metrics.write_text(json.dumps(rows[0] if len(rows) == 1 else rows, indent=2) + '\n')
    return written + [metrics]


def main(args: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='plot', description=__doc__.split('\n')[0])
    parser.add_argument('runs', nargs='+', type=Path, metavar='RUN_DIR_OR_BAG')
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
