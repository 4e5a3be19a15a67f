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

"""The run folder of a SIL run: metrics.json, the paper-style figure, the bag, report.md."""
from __future__ import annotations

import json
from pathlib import Path
from typing import List, Mapping, Optional

import numpy as np

from ..core.metrics import METRIC_KEYS
from ..core.scenarios import Scenario
from .figures import run_figure
from .tables import format_table

FIGURE = Path('figures') / 'run.png'


def _value(value: object) -> str:
    if value is None:
        return '-'
    return f'{value:.6g}' if isinstance(value, float) else str(value)


def _parameters(values: Mapping[str, object]) -> str:
    return ', '.join(f'`{name} = {_value(value)}`' for name, value in values.items())


def write_run_folder(out: Path, row: Mapping[str, object], trace: Mapping[str, np.ndarray],
                     scenario: Scenario, options: Mapping[str, object], note: str,
                     bag: Optional[Path] = None) -> Path:
    """Write metrics.json, the figure (if the run has samples) and report.md into ``out``.

    ``options`` are the entry script's settings on top of the scenario file; returns the path
    of report.md.
    """
    out.mkdir(parents=True, exist_ok=True)
    (out / 'metrics.json').write_text(json.dumps(dict(row), indent=2) + '\n')
    lines = [f"# SIL run: {row['scenario']}, {row['controller']}", '', note, '',
             '## Scenario and parameters', '', f'Scenario file `{scenario.path}`; run options '
             f'{_parameters(options)}.', '', f'Plant: {_parameters(scenario.plant)}.', '',
             f'Controller: {_parameters(scenario.controller)}.', '', '## Metrics', '',
             format_table([row]), '', '| key | value |', '|---|---|']
    lines += [f'| `{key}` | {_value(row[key])} |' for key in METRIC_KEYS]
    lines += ['', '## Figures', '', *_draw_figure(out, row, trace)]
    if bag is not None:
        lines += ['', '## Bag', '', f'`{bag.relative_to(out)}/` (rosbag2, metadata version 9): '
                  f'`ros2 bag info {bag}`, `plot {out}`.']
    report = out / 'report.md'
    report.write_text('\n'.join(lines) + '\n')
    return report


def _draw_figure(out: Path, row: Mapping[str, object],
                 trace: Mapping[str, np.ndarray]) -> List[str]:
    """Draw the run's figure; the report's lines about it."""
    if not trace['t'].size:
        return ['None: the run has no complete control instant.']
    run_figure(trace, f"{row['scenario']}: {row['controller']}", out / FIGURE)
    return [f'![run]({FIGURE.as_posix()})', '', 'Tracking, tracking error (inset: t >= 5 s or '
            'the second half), state y2, actuator input u and output V = D(u).']


def folder_listing(out: Path) -> str:
    """Every file of the run folder with its size, one per line."""
    files = sorted(p for p in out.rglob('*') if p.is_file())
    return '\n'.join(f'  {p.relative_to(out).as_posix():24s} {p.stat().st_size:>12,d} bytes'
                     for p in files)
