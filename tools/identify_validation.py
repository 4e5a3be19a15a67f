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

"""identify on random joints: how close the estimates come to the truth (docs/identification.md).

    .venv/bin/python tools/identify_validation.py --model normalized|physical [--count 20]
        [--first 0] [--seed 1] [--out rows.jsonl] [--no-loop]
    .venv/bin/python tools/identify_validation.py --table rows.jsonl [...]

Joint k: the experiment's scenario (config/identification/) with its plant constants times
factors drawn from U[0.7, 1.3] (``default_rng([seed, k])``; normalized b0, d1, d2; physical
inertia, damping, radius, k0) and the k-th dead-zone of the random dead-zone sets
(config/sweeps/random_deadzones_case1_encoder.yaml), the 16-bit encoder one period late. Its
20 s recording is the offline closed loop (equal to ``sil --record``'s in lockstep); the last
30 % is held out; a second recording of the same joint follows the multisine reference
(0.5 sin t + 0.3 sin 2.7t) for the free-run fit. With the loop (default), the file controller's
study row on the identified scenario is compared with the one on the true joint. One JSON line
per joint, then a Markdown table of every joint and the worst of each column (``--table``: the
table of rows written before).
"""
import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Dict, List

import numpy as np

from pm_joint_ros.core import identification as idf
from pm_joint_ros.core.parameters import ReferenceParameters, build_muscles
from pm_joint_ros.core.scenarios import Scenario, load_scenario, scenario_path
from pm_joint_ros.core.study_runs import FILE, run
from pm_joint_ros.core.uncertainty import load_uncertainty_set

EXPERIMENT = {'normalized': 'config/identification/case1_identification.yaml',
              'physical': 'config/identification/physical_identification.yaml'}
NOMINAL = {'normalized': 'case1_encoder', 'physical': 'physical_encoder'}
FACTORS = {'normalized': ('b0', 'd1', 'd2'),
           'physical': ('inertia', 'damping', 'radius', 'k0')}
DEADZONES = 'config/sweeps/random_deadzones_case1_encoder.yaml'
FACTOR_RANGE = (0.7, 1.3)
DURATION = 20.0
VALIDATION = 0.3
LOOP_KEYS = ('rms_e1_ss', 'tv_u_ss')


def joint(model: str, k: int, seed: int, deadzones) -> Dict[str, float]:
    """Joint k's plant values over the experiment's: scaled constants, the k-th dead-zone."""
    rng = np.random.default_rng([seed, k])
    base = load_scenario(EXPERIMENT[model])
    values = {name: float(base.plant[name]) * float(rng.uniform(*FACTOR_RANGE))
              for name in FACTORS[model]}
    values.update(deadzones.values(k))
    return values


def recording(scenario: Scenario, name: str) -> idf.Recording:
    trace = run(scenario, FILE, DURATION).trace
    return idf.Recording(name, trace['t'], trace['u'], trace['y1_measured'])


def with_plant(scenario: Scenario, plant: Dict[str, float], **controller) -> Scenario:
    return dataclasses.replace(scenario, plant={**scenario.plant, **plant},
                               controller={**scenario.controller, **controller})


def one_joint(model: str, k: int, seed: int, deadzones, loop: bool) -> Dict[str, object]:
    plant = joint(model, k, seed, deadzones)
    experiment = with_plant(load_scenario(EXPERIMENT[model]), plant)
    nominal = load_scenario(scenario_path(NOMINAL[model]))
    structure = idf.Structure(model, nominal.plant)
    true = true_combinations(model, experiment)
    head, tail = recording(experiment, f'joint{k}').split(VALIDATION)
    multisine = ReferenceParameters()
    second = recording(with_plant(experiment, {}, reference='multisine',
                                  multisine_amplitudes=list(multisine.multisine_amplitudes),
                                  multisine_frequencies=list(multisine.multisine_frequencies),
                                  reference_offset=0.0), f'joint{k}_multisine')
    row: Dict[str, object] = {'model': model, 'joint': k, **plant}
    try:
        fit = idf.identify(structure, [head])
    except idf.IdentificationError as err:
        return {**row, 'error': str(err)}
    errors = fit.combinations - true
    row.update(seconds=fit.seconds, delay=fit.delay, resolution=fit.resolution,
               resolution_exact=fit.resolution == experiment.plant['position_resolution'],
               residual_ratio=fit.residual_ratio,
               breakpoint_error=float(np.max(np.abs(errors[4:6]))),
               combination_error=float(np.max(np.abs(np.delete(errors, [4, 5])
                                                     / np.delete(true, [4, 5])))),
               combination_errors=dict(zip(idf.COMBINATIONS, (float(e) for e in errors))),
               held_out_fit=idf.validate(fit, tail).fit_percent,
               multisine_fit=idf.validate(fit, second).fit_percent,
               **({'radius_error': float(fit.theta[-1] / plant['radius'] - 1.0)}
                  if model == 'physical' else {}))
    if loop:
        identified = with_plant(nominal, fit.scenario_values())
        actual = with_plant(nominal, plant)
        rows = [run(s, FILE, DURATION).metrics for s in (identified, actual)]
        row.update({f'loop_{key}': (rows[0][key] / rows[1][key] - 1.0)
                    if rows[0][key] is not None and rows[1][key] else None
                    for key in LOOP_KEYS})
    return row


def true_combinations(model: str, scenario: Scenario) -> np.ndarray:
    """The identifiable combinations of the true joint: d1, d2, b0 s_l, b0 s_r, b1, b2, A_d."""
    p = scenario.plant
    b0, d1, d2 = (float(p[k]) for k in ('b0', 'd1', 'd2')) if model == 'normalized' \
        else build_muscles(p).linearized()
    return np.array([d1, d2, b0 * float(p['slope_lower']), b0 * float(p['slope_upper']),
                     float(p['deadzone_lower']), float(p['deadzone_upper']),
                     float(p['disturbance_amplitude'])])


def table(rows: List[Dict[str, object]]) -> str:
    columns = ('joint', 'seconds', 'delay', 'resolution_exact', 'breakpoint_error',
               'combination_error', 'residual_ratio', 'held_out_fit', 'multisine_fit') + tuple(
                   f'loop_{k}' for k in LOOP_KEYS)
    head = '| ' + ' | '.join(columns) + ' |'
    lines = [head, '|' + '---|' * len(columns)]

    def cell(value: object) -> str:
        if isinstance(value, float):
            return f'{value:.4g}'
        return '-' if value is None else str(value)
    for r in rows:
        lines.append('| ' + ' | '.join(cell(r.get(c)) for c in columns) + ' |')
    worst = {c: max((r[c] for r in rows if isinstance(r.get(c), float)), key=abs, default=None)
             for c in columns[1:] if c not in ('delay', 'resolution_exact')}
    worst.update(joint='worst', delay=sorted({r.get('delay') for r in rows}),
                 resolution_exact=all(r.get('resolution_exact') for r in rows))
    for name in ('held_out_fit', 'multisine_fit'):
        worst[name] = min((r[name] for r in rows if name in r), default=None)
    lines.append('| ' + ' | '.join(cell(worst.get(c)) for c in columns) + ' |')
    return '\n'.join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--model', choices=tuple(EXPERIMENT))
    parser.add_argument('--table', nargs='+', type=Path, default=None, metavar='ROWS',
                        help='print the table of JSON-line files instead')
    parser.add_argument('--count', type=int, default=20)
    parser.add_argument('--first', type=int, default=0)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--out', type=Path, default=None, help='JSON lines, appended per joint')
    parser.add_argument('--no-loop', action='store_true', help='without the study rows')
    args = parser.parse_args()
    if args.table:
        rows = [json.loads(line) for path in args.table for line in path.read_text().splitlines()]
        for model in sorted({r['model'] for r in rows}):
            print(f'{model}:\n\n' + table([r for r in rows if r['model'] == model]) + '\n')
        return 0
    if args.model is None:
        parser.error('--model is needed to run joints')
    deadzones = load_uncertainty_set(DEADZONES)
    rows = []
    for k in range(args.first, args.first + args.count):
        started = time.perf_counter()
        row = one_joint(args.model, k, args.seed, deadzones, not args.no_loop)
        row['wall'] = time.perf_counter() - started
        rows.append(row)
        print(json.dumps(row), flush=True)
        if args.out is not None:
            with args.out.open('a') as stream:
                stream.write(json.dumps(row) + '\n')
    print(table(rows))
    return 0


if __name__ == '__main__':
    sys.exit(main())
