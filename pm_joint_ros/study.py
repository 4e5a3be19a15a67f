"""Offline study (no ROS): every scenario with every controller, one metrics table.

    study [--duration SECONDS] [--out DIR] [--scenario FILE ...] [--controller NAME ...]
          [--rate HZ] [--no-figures]

Writes ``study.json`` (one row per scenario x controller, keys of SPEC §5), ``study.csv``,
``traces.npz`` (each run's trace, for ``plot``) and PNG figures in the manner of the paper's
Figs. 2-9.
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from .core.control_law import PRESETS, AdaptiveController, Law, OracleInverse
from .core.metrics import METRIC_KEYS
from .core.parameters import (ParameterError, Scenario, build_controller, build_plant,
                              build_reference, load_scenario)
from .core.run_samples import RUN_TRACE_KEYS
from .core.simulation import SimulationResult, simulate

CONTROLLERS = ('default', 'paper', 'pd', 'nn_no_compensator', 'oracle_inverse')
SCENARIOS = ('case1_no_deadzone', 'case1_deadzone', 'case2_deadzone', 'physical')
ROW_KEYS = ('scenario', 'controller', 'control_rate', 'duration') + METRIC_KEYS
TRACES = 'traces.npz'    # key 'SCENARIO/CONTROLLER/QUANTITY', float32: enough for the figures


def config_dir() -> Path:
    """The scenario files: the source tree's config/, else the installed share/pm_joint_ros/config.

    Installed, the share folder is found through the ament index (colcon), or else under the
    interpreter's prefix (pip).
    """
    source = Path(__file__).resolve().parent.parent / 'config'
    if source.is_dir():
        return source
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        try:
            return Path(get_package_share_directory('pm_joint_ros')) / 'config'
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    return Path(sys.prefix) / 'share' / 'pm_joint_ros' / 'config'


def scenario_path(name_or_path: str) -> Path:
    """A scenario given as a file path or as the stem of a file in config/."""
    path = Path(name_or_path)
    if path.suffix in ('.yaml', '.yml') or path.exists():
        return path
    return config_dir() / f'{name_or_path}.yaml'


def controller_for(scenario: Scenario, name: str):
    """The named controller of the study, built from the scenario's controller parameters.

    ``default`` and ``paper`` run the adaptive law with that preset's gains; ``pd`` and
    ``nn_no_compensator`` are the ablations with the ``default`` gains; ``oracle_inverse`` is
    ``nn_no_compensator`` followed by the exact inverse of the scenario's true dead-zone.
    """
    if name not in CONTROLLERS:
        raise ParameterError(f"controller {name!r} must be one of {', '.join(CONTROLLERS)}")
    preset = name if name in PRESETS else 'default'
    law = {'pd': Law.PD, 'nn_no_compensator': Law.NN_NO_COMPENSATOR,
           'oracle_inverse': Law.NN_NO_COMPENSATOR}.get(name, Law.ADAPTIVE_NN)
    gains = {field: getattr(PRESETS[preset], field)
             for field in PRESETS[preset].__dataclass_fields__}
    controller: AdaptiveController = build_controller(
        {**scenario.controller, **gains, 'law': law.value, 'preset': preset})
    if name == 'oracle_inverse':
        return OracleInverse(controller, build_plant(scenario.plant).actuator.deadzone)
    return controller


def run(scenario: Scenario, controller: str, duration: float,
        control_rate: Optional[float] = None) -> SimulationResult:
    """Simulate one scenario with one of the study's controllers."""
    rate = control_rate or scenario.control_rate
    setup = build_plant(scenario.plant)
    if control_rate:   # a faster rate needs a plant step no longer than its period
        setup.integration_step = min(setup.integration_step, 1.0 / rate)
    return simulate(setup, controller_for(scenario, controller),
                    build_reference(scenario.controller), rate, duration)


def row(scenario: Scenario, controller: str, rate: float, duration: float,
        result: SimulationResult) -> Dict[str, object]:
    return {'scenario': scenario.name, 'controller': controller, 'control_rate': rate,
            'duration': duration, **result.metrics}


def _cell(value: object, width: int) -> str:
    if value is None:
        text = '-'
    elif isinstance(value, bool):
        text = 'yes' if value else 'no'
    elif isinstance(value, float):
        text = f'{value:.3g}'
    else:
        text = str(value)
    return text.rjust(width)


TABLE_COLUMNS = ('rms_e1_ss', 'max_e1_ss', 't_settle_001', 'max_u', 'rms_u', 'tv_u_ss',
                 'zeta', 'diverged_at')


def format_table(rows: Sequence[Dict[str, object]]) -> str:
    """The rows as a fixed-width text table (also valid Markdown)."""
    head = ['scenario'.ljust(18), 'controller'.ljust(18)] + [c.rjust(12) for c in TABLE_COLUMNS]
    lines = ['| ' + ' | '.join(head) + ' |',
             '|' + '|'.join('-' * (len(h) + 2) for h in head) + '|']
    for r in rows:
        cells = [str(r['scenario']).ljust(18), str(r['controller']).ljust(18)]
        cells += [_cell(r[c], 12) for c in TABLE_COLUMNS]
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def write_outputs(rows: List[Dict[str, object]], traces: Dict[str, Dict[str, np.ndarray]],
                  out: Path) -> None:
    """study.json, study.csv and the traces (``traces``: 'SCENARIO/CONTROLLER' -> trace)."""
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out / TRACES, **{f'{run}/{key}': trace[key].astype(np.float32)
                                         for run, trace in traces.items()
                                         for key in RUN_TRACE_KEYS})
    (out / 'study.json').write_text(json.dumps(rows, indent=2) + '\n')
    with (out / 'study.csv').open('w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=ROW_KEYS)
        writer.writeheader()
        writer.writerows(rows)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='study', description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=20.0, help='simulated seconds per run')
    parser.add_argument('--out', type=Path, default=Path('study_out'), help='output folder')
    parser.add_argument('--scenario', action='append', help='scenario file or name in config/ '
                        f'(repeatable; default: {", ".join(SCENARIOS)})')
    parser.add_argument('--controller', action='append', choices=CONTROLLERS,
                        help='controller (repeatable; default: all)')
    parser.add_argument('--rate', type=float, default=None,
                        help='control rate in Hz (default: the scenario file\'s)')
    parser.add_argument('--no-figures', action='store_true', help='skip the PNG figures')
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error('--duration must be > 0')
    try:
        scenarios = [load_scenario(scenario_path(s)) for s in args.scenario or SCENARIOS]
    except ParameterError as err:
        print(f'study: {err}', file=sys.stderr)
        return 2
    rows: List[Dict[str, object]] = []
    every_trace: Dict[str, Dict[str, np.ndarray]] = {}
    for scenario in scenarios:
        traces = {}
        for name in args.controller or CONTROLLERS:
            started = time.perf_counter()
            result = run(scenario, name, args.duration, args.rate)
            rate = args.rate or scenario.control_rate
            rows.append(row(scenario, name, rate, args.duration, result))
            traces[name] = result.trace
            every_trace[f'{scenario.name}/{name}'] = result.trace
            print(f'  {scenario.name:18s} {name:18s} {time.perf_counter() - started:6.2f} s'
                  + ('  DIVERGED at t = %.3f s' % result.metrics['diverged_at']
                     if result.metrics['diverged'] else ''), file=sys.stderr)
        if not args.no_figures:
            _figures(scenario.name, traces, args.out)
    write_outputs(rows, every_trace, args.out)
    print(format_table(rows))
    print(f'\nwrote {args.out / "study.json"}, {args.out / "study.csv"}, {args.out / TRACES}'
          + ('' if args.no_figures else f' and figures in {args.out}/'))
    return 0


def _figures(scenario: str, traces: Dict[str, Dict], out: Path) -> None:
    from .figures import overlay_figure, run_figure
    for name, trace in traces.items():
        if trace['t'].size:
            run_figure(trace, f'{scenario}: {name}', out / f'{scenario}_{name}.png')
    overlay_figure(traces, 'e1', r'$e_1$ (rad)', f'{scenario}: tracking error per controller',
                   out / f'{scenario}_e1_overlay.png')


if __name__ == '__main__':
    sys.exit(main())
