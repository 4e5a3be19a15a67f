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
        [--first 0] [--seed 1] [--out rows.jsonl] [--work DIR] [--domain 60] [--no-loop]
        [--tune-trials 24] [--tune-draws 16]
    .venv/bin/python tools/identify_validation.py --table rows.jsonl [...]

Joint k: the experiment's scenario (config/identification/) with its plant constants times
factors drawn from U[0.7, 1.3] (``default_rng([seed, k])``; normalized b0, d1, d2; physical
inertia, damping, radius, k0) and the k-th dead-zone of the random dead-zone sets
(config/sweeps/random_deadzones_case1_encoder.yaml), the 16-bit encoder one period late. Its
scenario file is written to WORK/MODEL_k/ and recorded by ``sil --record --executor events``
(the real nodes in lockstep, a rosbag2 bag; a whole one already in WORK is reused): 20 s of the
experiment, and a second recording of MULTISINE_SECONDS of the same joint following the
multisine reference (0.5 sin t + 0.3 sin 2.7t).
``identify`` (the command, timed: wall and CPU) fits the first 70 % of the experiment's, validates
on its last 30 % and on the multisine one (``--check``), and writes ``tune.yaml`` with the bars
of BARS. With the loop (default): the file controller's study row on the identified scenario
against the true joint's, and ``tune`` (``--tune-trials`` x ``--tune-draws``, in this process)
on the identified ``sweep.yaml``, its best gains run on the true joint against the bars. One
JSON line per joint, then a Markdown table of every joint and the worst of each column
(``--table``: the tables of rows written before, with a second of the tunes: the file's gains'
and the best trial's pass rate on the identified set, its certification, the true joint's row).
"""
import argparse
import dataclasses
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np
import yaml

from pm_joint_ros.core.parameters import ReferenceParameters, build_muscles
from pm_joint_ros.core.scenarios import Scenario, load_scenario, scenario_path
from pm_joint_ros.core.study_runs import FILE, run
from pm_joint_ros.core.uncertainty import load_uncertainty_set

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
EXPERIMENT = {'normalized': ROOT / 'config/identification/case1_identification.yaml',
              'physical': ROOT / 'config/identification/physical_identification.yaml'}
NOMINAL = {'normalized': 'case1_encoder', 'physical': 'physical_encoder'}
FACTORS = {'normalized': ('b0', 'd1', 'd2'),
           'physical': ('inertia', 'damping', 'radius', 'k0')}
DEADZONES = ROOT / 'config/sweeps/random_deadzones_case1_encoder.yaml'
# the bars the tuned gains must meet on the true joint: the encoder set's, the realistic joint's
BARS = {'normalized': DEADZONES, 'physical': ROOT / 'config/sweeps/realistic_joint.yaml'}
# the tune templates: each model's adaptive_inverse gains and ranges that hold its file's gains
TUNE_GAINS = {'normalized': ROOT / 'config/tune/case1_encoder.yaml',
              'physical': ROOT / 'config/tune/realistic_joint_local.yaml'}
FACTOR_RANGE = (0.7, 1.3)
DURATION = 20.0
MULTISINE_SECONDS = 10.0
VALIDATION = 0.3
LOOP_KEYS = ('rms_e1_ss', 'tv_u_ss')
COMBINATIONS = ('d1', 'd2', 'gain_lower', 'gain_upper', 'deadzone_lower', 'deadzone_upper',
                'disturbance_amplitude')
TUNE_COLUMNS = ('joint', 'baseline_pass_rate', 'best_trial', 'best_pass_rate', 'certified',
                'tune_seconds', 'tuned_rms_e1_ss', 'tuned_tv_u_ss', 'tuned_within_bars')
SUMMARY = re.compile(r'delay (\d+), residual \S+ rad = (\S+) x the floor')
VALIDATION_LINE = re.compile(r'validation (\S+): fit (\S+) %')


def joint(model: str, k: int, seed: int, deadzones) -> Dict[str, float]:
    """Joint k's plant values over the experiment's: scaled constants, the k-th dead-zone."""
    rng = np.random.default_rng([seed, k])
    base = load_scenario(EXPERIMENT[model])
    values = {name: float(base.plant[name]) * float(rng.uniform(*FACTOR_RANGE))
              for name in FACTORS[model]}
    values.update(deadzones.values(k))
    return values


def write_scenario(path: Path, model: str, plant: Dict[str, float], **controller) -> Path:
    """The experiment's scenario file with this joint's plant (and controller entries)."""
    document = yaml.safe_load(EXPERIMENT[model].read_text())
    document['plant']['ros__parameters'].update(plant)
    document['controller']['ros__parameters'].update(controller)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def command(args: List[object], domain: int) -> Dict[str, float]:
    """Run a command of the package; its wall and CPU seconds (its children's included)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run([str(a) for a in args], capture_output=True, text=True,
                          env={**os.environ, 'ROS_DOMAIN_ID': str(domain)})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {'status': done.returncode, 'stdout': done.stdout, 'stderr': done.stderr,
            'wall': time.perf_counter() - started,
            'cpu': after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime}


def record(scenario_file: Path, out: Path, duration: float, domain: int) -> Dict[str, float]:
    """``sil FILE --record``: the run folder ``out`` with its bag (a whole one made is kept).

    A run folder without metrics.json of ``duration`` (an interrupted run's bag) is made again.
    """
    metrics = out / 'metrics.json'
    if metrics.is_file() and json.loads(metrics.read_text())['duration'] >= duration - 1e-6:
        return {'wall': None}
    if out.exists():
        shutil.rmtree(out)
    done = command([BIN / 'sil', scenario_file, '--record', '--out', out, '--duration',
                    duration, '--executor', 'events'], domain)
    if done['status'] != 0:
        raise RuntimeError(f'sil {scenario_file}: status {done["status"]}: '
                           + done['stderr'].strip().splitlines()[-1])
    return done


def with_plant(scenario: Scenario, plant: Dict[str, float]) -> Scenario:
    return dataclasses.replace(scenario, plant={**scenario.plant, **plant})


def tune_template(work: Path, model: str, trials: int, draws: int) -> Path:
    """A small tune file: the model's TUNE_GAINS, ``trials`` x ``draws``, certified on those."""
    document = yaml.safe_load(TUNE_GAINS[model].read_text())
    document.update(sweep=str(BARS[model]), trials=trials, draws=draws, certify=draws)
    path = work / f'tune_{model}.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def within(metrics: Dict[str, object], bars: Dict[str, float]) -> bool:
    return all(metrics[k] is not None and metrics[k] <= bound for k, bound in bars.items())


def one_joint(model: str, k: int, seed: int, deadzones, args) -> Dict[str, object]:
    plant = joint(model, k, seed, deadzones)
    folder = args.work / f'{model}_{k}'
    experiment = write_scenario(folder / 'experiment.yaml', model, plant)
    multisine = ReferenceParameters()
    second = write_scenario(folder / 'multisine.yaml', model, plant, reference='multisine',
                            multisine_amplitudes=list(multisine.multisine_amplitudes),
                            multisine_frequencies=list(multisine.multisine_frequencies),
                            reference_offset=0.0)
    row: Dict[str, object] = {'model': model, 'joint': k, **plant}
    row['sil_wall'] = record(experiment, folder / 'experiment', DURATION, args.domain)['wall']
    record(second, folder / 'multisine', MULTISINE_SECONDS, args.domain)
    bars = load_uncertainty_set(BARS[model]).bars
    identified_dir = folder / 'identified'
    done = command([BIN / 'identify', folder / 'experiment', '--model', model, '--out',
                    identified_dir, '--check', folder / 'multisine', '--bars',
                    ','.join(f'{m}={b!r}' for m, b in bars.items()), '--tune',
                    tune_template(args.work, model, max(args.tune_trials, 1),
                                  args.tune_draws)], args.domain)
    row.update(seconds=done['wall'], cpu_seconds=done['cpu'], load=os.getloadavg()[0],
               status=done['status'])
    summary = SUMMARY.search(done['stdout'])
    fits = dict(VALIDATION_LINE.findall(done['stdout']))
    if done['status'] == 2 or summary is None:
        return {**row, 'error': done['stderr'].strip()}
    row.update(delay=int(summary.group(1)), residual_ratio=float(summary.group(2)),
               held_out_fit=float(fits['experiment']), multisine_fit=float(fits['multisine']))
    if done['status'] != 0:
        return {**row, 'error': done['stderr'].strip()}
    truth = load_scenario(experiment)
    identified = load_scenario(identified_dir / 'identified.yaml')
    true = combinations_of(model, truth)
    errors = combinations_of(model, identified) - true
    row.update(resolution_exact=identified.plant['position_resolution']
               == truth.plant['position_resolution'],
               breakpoint_error=float(np.max(np.abs(errors[4:6]))),
               combination_error=float(np.max(np.abs(np.delete(errors, [4, 5])
                                                     / np.delete(true, [4, 5])))),
               combination_errors=dict(zip(COMBINATIONS, (float(e) for e in errors))),
               **({'radius_error': float(identified.plant['radius'] / plant['radius'] - 1.0)}
                  if model == 'physical' else {}))
    if args.no_loop:
        return row
    nominal = load_scenario(scenario_path(NOMINAL[model]))
    actual = with_plant(nominal, plant)
    rows = [run(s, FILE, DURATION).metrics for s in (identified, actual)]
    row.update({f'loop_{key}': (rows[0][key] / rows[1][key] - 1.0)
                if rows[0][key] is not None and rows[1][key] else None
                for key in LOOP_KEYS})
    if not args.tune_trials:
        return row
    tuned = command([BIN / 'tune', identified_dir / 'tune.yaml', '--out', folder / 'tune',
                     '--workers', 0, '--no-figures'], args.domain)
    if tuned['status'] != 0:
        return {**row, 'error': 'tune: ' + tuned['stderr'].strip()[-300:]}
    best = with_plant(load_scenario(folder / 'tune' / 'best.yaml'), plant)
    metrics = run(best, FILE, DURATION).metrics
    row.update(tune_seconds=tuned['wall'], tuned_rms_e1_ss=metrics['rms_e1_ss'],
               tuned_tv_u_ss=metrics['tv_u_ss'], tuned_within_bars=within(metrics, bars),
               **tune_summary(folder / 'tune' / 'summary.json'))
    return row


def tune_summary(path: Path) -> Dict[str, object]:
    """What the tune on the identified set said: the file's gains' and the best's pass rates."""
    summary = json.loads(path.read_text())
    certification = summary['certification']
    return {'baseline_pass_rate': summary['baseline']['pass_rate'],
            'best_trial': summary['best']['trial'], 'best_pass_rate': summary['best']['pass_rate'],
            'certified': f"{certification['passed']}/{certification['runs']}"}


def combinations_of(model: str, scenario: Scenario) -> np.ndarray:
    """A joint's identifiable combinations: d1, d2, b0 s_l, b0 s_r, b1, b2, A_d."""
    p = scenario.plant
    b0, d1, d2 = (float(p[k]) for k in ('b0', 'd1', 'd2')) if model == 'normalized' \
        else build_muscles(p).linearized()
    return np.array([d1, d2, b0 * float(p['slope_lower']), b0 * float(p['slope_upper']),
                     float(p['deadzone_lower']), float(p['deadzone_upper']),
                     float(p['disturbance_amplitude'])])


def cell(value: object) -> str:
    if isinstance(value, float):
        return f'{value:.4g}'
    return '-' if value is None else str(value)


def markdown_lines(columns: Sequence[str], rows: List[Dict[str, object]]) -> List[str]:
    """The head, the rule and a line per row of ``columns`` of the rows."""
    return ['| ' + ' | '.join(columns) + ' |', '|' + '---|' * len(columns)] + \
        ['| ' + ' | '.join(cell(r.get(c)) for c in columns) + ' |' for r in rows]


def tune_table(rows: List[Dict[str, object]]) -> str:
    """The tune on each identified joint: on the identified set, then its best on the true one."""
    return '\n'.join(markdown_lines(TUNE_COLUMNS, [r for r in rows if 'tuned_within_bars' in r]))


def table(rows: List[Dict[str, object]]) -> str:
    columns = ('joint', 'seconds', 'cpu_seconds', 'load', 'delay', 'resolution_exact',
               'breakpoint_error', 'combination_error', 'residual_ratio', 'held_out_fit',
               'multisine_fit') + tuple(f'loop_{k}' for k in LOOP_KEYS) + ('tuned_within_bars',)
    lines = markdown_lines(columns, rows)
    worst = {c: max((r[c] for r in rows if isinstance(r.get(c), float)), key=abs, default=None)
             for c in columns[1:] if c not in ('delay', 'resolution_exact')}
    tuned = [r['tuned_within_bars'] for r in rows if 'tuned_within_bars' in r]
    worst.update(joint='worst', delay=sorted({r.get('delay') for r in rows}),
                 resolution_exact=f"{sum(bool(r.get('resolution_exact')) for r in rows)}"
                 f'/{len(rows)}', tuned_within_bars=f'{sum(tuned)}/{len(tuned)}')
    for name in ('held_out_fit', 'multisine_fit'):
        worst[name] = min((r[name] for r in rows if name in r), default=None)
    lines.append('| ' + ' | '.join(cell(worst.get(c)) for c in columns) + ' |')
    return '\n'.join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--model', nargs='+', choices=tuple(EXPERIMENT),
                        help='one or both: joint k of each in turn')
    parser.add_argument('--table', nargs='+', type=Path, default=None, metavar='ROWS',
                        help='print the table of JSON-line files instead')
    parser.add_argument('--count', type=int, default=20)
    parser.add_argument('--first', type=int, default=0)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--out', type=Path, default=None, help='JSON lines, appended per joint')
    parser.add_argument('--work', type=Path, default=Path('identify_validation'),
                        help='the joints\' scenario files, recordings, fits and tunes')
    parser.add_argument('--domain', type=int, default=0, help='ROS_DOMAIN_ID of the sil runs')
    parser.add_argument('--tune-trials', type=int, default=24, help='0: no tune')
    parser.add_argument('--tune-draws', type=int, default=16)
    parser.add_argument('--no-loop', action='store_true',
                        help='without the study rows and the tune')
    args = parser.parse_args()
    if args.table:
        latest = {(r['model'], r['joint']): r for r in (
            json.loads(line) for path in args.table for line in path.read_text().splitlines())}
        rows = [latest[key] for key in sorted(latest)]     # a joint run again: its last row
        for model in sorted({r['model'] for r in rows}):
            of_model = [r for r in rows if r['model'] == model]
            print(f'{model}:\n\n' + table(of_model) + '\n\n' + tune_table(of_model) + '\n')
        return 0
    if args.model is None:
        parser.error('--model is needed to run joints')
    deadzones = load_uncertainty_set(DEADZONES)
    rows = []
    args.work.mkdir(parents=True, exist_ok=True)
    for k, model in ((k, m) for k in range(args.first, args.first + args.count)
                     for m in args.model):
        started = time.perf_counter()
        row = one_joint(model, k, args.seed, deadzones, args)
        row['wall'] = time.perf_counter() - started
        rows.append(row)
        print(json.dumps(row), flush=True)
        if args.out is not None:
            with args.out.open('a') as stream:
                stream.write(json.dumps(row) + '\n')
    for model in args.model:
        print(f'{model}:\n\n' + table([r for r in rows if r['model'] == model]) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
