"""The run folder of a SIL run: metrics.json, the paper-style figure, the bag, report.md."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from .core.metrics import METRIC_KEYS
from .figures import run_figure
from .study import format_table


def _value(value: object) -> str:
    if value is None:
        return '-'
    return f'{value:.6g}' if isinstance(value, float) else str(value)


def write_run_folder(out: Path, row: Mapping[str, object], trace: Mapping[str, np.ndarray],
                     scenario_file: Path, bag: Optional[Path] = None,
                     note: str = '') -> Path:
    """Write metrics.json, the figure (if the run has samples) and report.md into ``out``.

    Returns the path of report.md.
    """
    out.mkdir(parents=True, exist_ok=True)
    (out / 'metrics.json').write_text(json.dumps(dict(row), indent=2) + '\n')
    lines = [f"# SIL run: {row['scenario']}, {row['controller']}", '',
             f"{row['duration']:g} s simulated at {row['control_rate']:g} Hz. {note}".rstrip(),
             '', '## Scenario', '', f'`{scenario_file}`:', '', '```yaml',
             scenario_file.read_text().rstrip(), '```', '', '## Metrics', '',
             format_table([row]), '', '| key | value |', '|---|---|']
    lines += [f'| `{key}` | {_value(row[key])} |' for key in METRIC_KEYS]
    lines += ['', '## Figures', '']
    if trace['t'].size:
        figure = run_figure(trace, f"{row['scenario']}: {row['controller']}",
                            out / 'figures' / 'run.png')
        lines += [f'![run]({figure.relative_to(out)})', '',
                  'Tracking, tracking error (inset: t >= 5 s or the second half), state y2, '
                  'actuator input u and output V = D(u).']
    else:
        lines += ['None: the run has no complete control instant.']
    if bag is not None:
        lines += ['', '## Bag', '', f'`{bag.relative_to(out)}/` (rosbag2, metadata version 9): '
                  f'`ros2 bag info {bag}`, `plot {out}`.']
    report = out / 'report.md'
    report.write_text('\n'.join(lines) + '\n')
    return report
