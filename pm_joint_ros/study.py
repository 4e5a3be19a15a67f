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

"""Offline study (no ROS): every scenario with its own controller and the presets, one table.

    study [--duration SECONDS] [--out DIR] [--scenario FILE ...] [--controller NAME ...]
          [--rate HZ] [--no-figures] [--random-deadzones N [--seed S]]

A row named by a law alone (``adaptive_nn``) runs the scenario file's own controller, its law,
preset and gains, exactly as ``sil`` runs the file; a row ``LAW:PRESET`` runs that law with that
preset's gains over the file's other controller settings (column ``gains``: file or preset).

Writes ``study.json`` (one row per scenario x controller, the metrics of docs/design.md §5 and the
compensation metrics), ``study.csv``, ``traces.npz`` (each run's trace, for ``plot``) and PNG
figures in the manner of the paper's Figs. 2-9. With ``--random-deadzones N`` it runs instead N
seeded random dead-zones on the plants of Case 1 and Case 2, without figures or traces, and adds
``summary.json``: per plant and controller, the worst and median of each compensator bar
(docs/compensator.md, Results).
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import re
import statistics
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .core.parameters import ParameterError
from .core.run_samples import RUN_TRACE_KEYS, STUDY_TRACES
from .core.scenarios import Scenario, load_scenario, scenario_path
from .core.study_runs import (CONTROLLERS, DEADZONE_KEYS, FILE, ORACLE,  # noqa: F401
                              PRESET_CONTROLLERS, ROW_KEYS, controller_for, row, row_name, run)
from .output.tables import format_table, markdown_table

SCENARIOS = ('case1_no_deadzone', 'case1_deadzone', 'case2_deadzone', 'physical',
             'case1_valve', 'case2_valve', 'case1_encoder', 'case2_encoder', 'physical_encoder')

# The random dead-zones, the plants they go on, and what the study compares on them
RANDOM_RANGES = {'deadzone_lower': (-5.0, -1.0), 'deadzone_upper': (1.0, 6.0),
                 'slope_lower': (0.5, 1.5), 'slope_upper': (0.5, 1.5)}
RANDOM_PLANTS = ('case1_deadzone', 'case2_deadzone')
RANDOM_CONTROLLERS = ('adaptive_inverse:inverse', 'adaptive_nn:default',
                      'nn_no_compensator:default', f'{ORACLE}:default', 'pd:default')
RANDOM_BARS = {'rms_e1_ss': 2e-4, 'tv_u_ss': 10.0}   # every random dead-zone within these
# The random physical joints: the constants scaled, and by how much
RANDOM_JOINT = 'physical'
JOINT_FACTORS = ('inertia', 'damping', 'radius', 'k0')
JOINT_FACTOR_RANGE = (0.7, 1.3)
RANDOM_SUFFIX = re.compile(r'_(rdz|rj)\d+$')


def random_deadzone_scenarios(count: int, seed: int,
                              plants: Sequence[str] = RANDOM_PLANTS) -> List[Scenario]:
    """``count`` seeded random dead-zones (RANDOM_RANGES), each on every one of ``plants``.

    The k-th dead-zone is the same on every plant; the scenario is named ``PLANT_rdzKK``.
    """
    rng = np.random.default_rng(seed)
    zones = [{key: float(rng.uniform(*RANDOM_RANGES[key])) for key in DEADZONE_KEYS}
             for _ in range(count)]
    scenarios = []
    for plant in plants:
        base = load_scenario(scenario_path(plant))
        for k, zone in enumerate(zones):
            scenarios.append(dataclasses.replace(base, name=f'{plant}_rdz{k:02d}',
                                                 plant={**base.plant, **zone}))
    return scenarios


def random_joint_scenarios(count: int, seed: int, joint: str = RANDOM_JOINT) -> List[Scenario]:
    """``count`` seeded random physical joints: ``joint`` with JOINT_FACTORS' constants scaled.

    Each of inertia, damping, lever radius and k0 is multiplied by a factor drawn uniformly from
    JOINT_FACTOR_RANGE, in that order per joint; the scenario is named ``JOINT_rjKK``.
    """
    rng = np.random.default_rng(seed)
    base = load_scenario(scenario_path(joint))
    scenarios = []
    for k in range(count):
        scaled = {key: base.plant[key] * float(rng.uniform(*JOINT_FACTOR_RANGE))
                  for key in JOINT_FACTORS}
        scenarios.append(dataclasses.replace(base, name=f'{joint}_rj{k:02d}',
                                             plant={**base.plant, **scaled}))
    return scenarios


def _statistic(values: List[Optional[float]], worst) -> Optional[float]:
    known = [v for v in values if v is not None]
    return worst(known) if len(known) == len(values) and known else None


def summarize(rows: Sequence[Dict[str, object]]) -> List[Dict[str, object]]:
    """Per plant and controller over the random dead-zones: worst and median of each bar.

    A diverged run has no steady-state metric: it makes the worst value null and counts as
    outside the bars.
    """
    groups: Dict[Tuple[str, str], List[Dict[str, object]]] = {}
    for r in rows:
        groups.setdefault((RANDOM_SUFFIX.sub('', str(r['scenario'])), str(r['controller'])),
                          []).append(r)
    summary = []
    for (plant, controller), members in groups.items():
        entry: Dict[str, object] = {'plant': plant, 'controller': controller,
                                    'runs': len(members)}
        entry['within_bars'] = sum(all(m[k] is not None and m[k] <= bar
                                       for k, bar in RANDOM_BARS.items()) for m in members)
        for key in ('rms_e1_ss', 'tv_u_ss', 'max_u_after_1s'):
            values = [m[key] for m in members]
            entry[f'worst_{key}'] = _statistic(values, max)
            entry[f'median_{key}'] = _statistic(values, statistics.median)
        corr = [m['corr_udl_eta'] for m in members]
        entry['worst_corr_udl_eta'] = _statistic(corr, min)
        entry['median_corr_udl_eta'] = _statistic(corr, statistics.median)
        summary.append(entry)
    return summary


SUMMARY_COLUMNS = ('within_bars', 'worst_rms_e1_ss', 'median_rms_e1_ss', 'worst_tv_u_ss',
                   'median_tv_u_ss', 'worst_corr_udl_eta', 'worst_max_u_after_1s')


def format_summary(summary: Sequence[Dict[str, object]]) -> str:
    """The summary as a Markdown table; within_bars is 'n/runs'."""
    return markdown_table(('plant', 'controller') + SUMMARY_COLUMNS, 2, [
        [e['plant'], e['controller'], f"{e['within_bars']}/{e['runs']}"]
        + [e[c] for c in SUMMARY_COLUMNS[1:]] for e in summary])


def write_outputs(rows: List[Dict[str, object]], traces: Dict[str, Dict[str, np.ndarray]],
                  out: Path) -> None:
    """study.json, study.csv and, if any, the traces ('SCENARIO/CONTROLLER' -> trace)."""
    out.mkdir(parents=True, exist_ok=True)
    if traces:
        np.savez_compressed(out / STUDY_TRACES, **{
            f'{run}/{key}': trace[key].astype(np.float32)
            for run, trace in traces.items() for key in RUN_TRACE_KEYS})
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
    parser.add_argument('--random-deadzones', type=int, default=0, metavar='N',
                        help='instead of the scenarios: N seeded random dead-zones on each of '
                        'the --random-plants, no figures, plus summary.json')
    parser.add_argument('--random-plants', nargs='+', default=list(RANDOM_PLANTS),
                        metavar='SCENARIO', help='the plants of --random-deadzones (default: '
                        f'{" ".join(RANDOM_PLANTS)}; e.g. case1_valve case2_valve)')
    parser.add_argument('--random-joints', type=int, default=0, metavar='N',
                        help=f'instead of the scenarios: N seeded random {RANDOM_JOINT} joints '
                        f'({", ".join(JOINT_FACTORS)} each scaled by a uniform factor in '
                        f'[{JOINT_FACTOR_RANGE[0]:g}, {JOINT_FACTOR_RANGE[1]:g}]), plus '
                        'summary.json')
    parser.add_argument('--seed', type=int, default=1,
                        help='seed of --random-deadzones and --random-joints')
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error('--duration must be > 0')
    random_runs = args.random_deadzones or args.random_joints
    if args.random_deadzones < 0 or args.random_joints < 0 or (random_runs and args.scenario) \
            or (args.random_deadzones and args.random_joints):
        parser.error('--random-deadzones or --random-joints takes N >= 0, one of them, and no '
                     '--scenario')
    try:
        scenarios = random_deadzone_scenarios(args.random_deadzones, args.seed,
                                              args.random_plants) if args.random_deadzones \
            else random_joint_scenarios(args.random_joints, args.seed) if args.random_joints \
            else [load_scenario(scenario_path(s)) for s in args.scenario or SCENARIOS]
    except ParameterError as err:
        print(f'study: {err}', file=sys.stderr)
        return 2
    figures = not (args.no_figures or random_runs)
    controllers = args.controller or (RANDOM_CONTROLLERS if random_runs else CONTROLLERS)
    rows: List[Dict[str, object]] = []
    every_trace: Dict[str, Dict[str, np.ndarray]] = {}
    for scenario in scenarios:
        traces = {}
        for name in controllers:
            started = time.perf_counter()
            result = run(scenario, name, args.duration, args.rate)
            rate = args.rate or scenario.control_rate
            rows.append(row(scenario, name, rate, args.duration, result))
            label = row_name(scenario, name)
            traces[label] = result.trace
            if not random_runs:
                every_trace[f'{scenario.name}/{label}'] = result.trace
            print(f'  {scenario.name:18s} {name:26s} {time.perf_counter() - started:6.2f} s'
                  + ('  DIVERGED at t = %.3f s' % result.metrics['diverged_at']
                     if result.metrics['diverged'] else ''), file=sys.stderr)
        if figures:
            _figures(scenario.name, traces, args.out)
    write_outputs(rows, every_trace, args.out)
    print(format_table(rows))
    if random_runs:
        summary = summarize(rows)
        (args.out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
        what = 'dead-zones' if args.random_deadzones else f'{RANDOM_JOINT} joints'
        print(f'\n{random_runs} random {what}, seed {args.seed}; within_bars: '
              + ', '.join(f'{k} <= {v:g}' for k, v in RANDOM_BARS.items()) + '\n')
        print(format_summary(summary))
    print(f'\nwrote {args.out / "study.json"}, {args.out / "study.csv"}'
          + (f', {args.out / STUDY_TRACES} and figures in {args.out}/' if figures else
             f', {args.out / STUDY_TRACES}' if every_trace else '')
          + (f', {args.out / "summary.json"}' if random_runs else ''))
    return 0


def _figures(scenario: str, traces: Dict[str, Dict], out: Path) -> None:
    from .output.figures import file_stem, overlay_figure, run_figure
    for name, trace in traces.items():
        if trace['t'].size:
            run_figure(trace, f'{scenario}: {name}', out / f'{scenario}_{file_stem(name)}.png')
    overlay_figure(traces, 'e1', r'$e_1$ (rad)', f'{scenario}: tracking error per controller',
                   out / f'{scenario}_e1_overlay.png')


if __name__ == '__main__':
    sys.exit(main())
