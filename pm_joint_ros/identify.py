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

"""Identify a joint from recordings: its plant, dead-zone and sensor as a scenario file.

    identify RECORDING [RECORDING ...] [--model normalized|physical] [--nominal SCENARIO]
             [--out DIR] [--validation 0.3] [--max-residual 2.0]
             [--check RECORDING ...] [--bars METRIC=BOUND,...] [--tune TUNE.yaml]

Each RECORDING is a bag or a run folder of ``sil --record`` / ``record`` (MCAP or sqlite3); only
``voltage_command`` and the measured ``joint_states`` are read. The first part of each is fitted
(output error, multiple shooting, docs/identification.md), the last ``--validation`` fraction is
held out; each ``--check`` recording (a second one with another reference) only validates.
Writes to DIR ``identified.yaml`` (the nominal scenario file with the identified plant
and sensor: ``study``, ``sil``, ``sweep`` and the nodes take it as it is), ``sweep.yaml`` (each
fitted parameter uniform over its 95 % interval; ``--bars`` its bars) and ``report.md`` with its
figure; with ``--tune``, ``tune.yaml``: that tune file's gains, trials and draws over
``sweep.yaml`` (the tune file's sweep's bars unless ``--bars``), for ``tune``. A fit whose
residual is more than ``--max-residual`` times the encoder's floor (a false minimum, or a joint
the model does not describe) writes only the report and ends with status 1; bad input
(a missing topic, too short, a command that never leaves the dead-zone) with status 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Dict, Optional, Sequence

import yaml

from .core.identification import (SWEEP_COUNT, Structure, VALIDATION_WINDOW, fitted_trace,
                                  identify, scenario_document, sweep_document, validate)
from .core.parameters import ParameterError
from .core.scenarios import load_scenario, read_yaml, scenario_path
from .core.tuning import TuneSettings, load_tune_file
from .core.uncertainty import check_bars, load_uncertainty_set
from .output.identification_report import summary_lines, write_report
from .ros.bag import BagError, read_recording

NOMINAL = {'normalized': 'case1_encoder', 'physical': 'physical_encoder'}


def parse_bars(text: str) -> Dict[str, float]:
    """``--bars rms_e1_ss=1e-3,tv_u_ss=20`` as ``{metric: bound}``, checked."""
    given: Dict[str, object] = {}
    for item in text.split(','):
        name, _, bound = item.partition('=')
        try:
            given[name.strip()] = float(bound)
        except ValueError:
            given[name.strip()] = bound
    try:
        return check_bars(given)
    except ParameterError as err:
        raise ParameterError(f'--bars {text!r}: {err} (METRIC=BOUND,...)') from None


def tune_bars(template: TuneSettings, bars: Dict[str, float]) -> Dict[str, float]:
    """The bars a tune over sweep.yaml takes: ``bars``, else the ``--tune`` file's sweep's."""
    chosen = bars or template.uset.bars
    if not chosen:
        raise ParameterError(f'--tune {template.path}: its sweep {template.uset.path} has no '
                             'bars and no --bars is given: tune needs bars')
    return chosen


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='identify', description=__doc__.split('\n')[0])
    parser.add_argument('recordings', nargs='+', type=Path, metavar='RECORDING',
                        help='bag, or run folder of sil --record')
    parser.add_argument('--model', choices=tuple(NOMINAL), default='normalized')
    parser.add_argument('--nominal', default=None,
                        help='scenario whose values the data cannot replace, and whose '
                        'controller the identified file keeps (default: case1_encoder, '
                        'physical_encoder)')
    parser.add_argument('--out', type=Path, default=Path('identified'))
    parser.add_argument('--validation', type=float, default=0.3,
                        help='fraction of each recording held out (0 to 0.8)')
    parser.add_argument('--max-residual', type=float, default=2.0,
                        help='largest residual, in encoder floors, that is written as a scenario')
    parser.add_argument('--check', nargs='+', type=Path, default=[], metavar='RECORDING',
                        help='recordings only validated, not fitted (another reference)')
    parser.add_argument('--bars', default=None, metavar='METRIC=BOUND,...',
                        help='bars of sweep.yaml, e.g. rms_e1_ss=1e-3,tv_u_ss=20')
    parser.add_argument('--tune', type=Path, default=None, metavar='TUNE.yaml',
                        help='write tune.yaml beside sweep.yaml with this tune file\'s gains, '
                        'trials and draws')
    args = parser.parse_args(argv)
    if not 0.0 <= args.validation <= 0.8:
        parser.error(f'--validation {args.validation}: expected a fraction from 0 to 0.8')
    try:
        nominal_path = scenario_path(args.nominal or NOMINAL[args.model])
        nominal = load_scenario(nominal_path)
        if nominal.plant['model'] != args.model:
            raise ParameterError(f"{nominal_path}: model is '{nominal.plant['model']}', "
                                 f'expected {args.model} (--model)')
        bars = parse_bars(args.bars) if args.bars is not None else {}
        template = load_tune_file(args.tune) if args.tune is not None else None
        if template is not None:
            bars = tune_bars(template, bars)
        recordings = [read_recording(p) for p in args.recordings]
        checks = [read_recording(p) for p in args.check]
        parts = [rec.split(args.validation) for rec in recordings]
        fit = identify(Structure(args.model, nominal.plant), [head for head, _ in parts])
    except (ParameterError, BagError) as err:
        print(f'identify: {err}', file=sys.stderr)
        return 2
    validations = {rec.name: validate(fit, rec) for rec in [tail for _, tail in parts] + checks
                   if len(rec.t) * rec.period >= VALIDATION_WINDOW}
    refused = None if fit.at_floor(args.max_residual) else (
        f'the residual {fit.residual:.3g} rad is {fit.residual_ratio:.3g} x the encoder\'s floor '
        f'{fit.floor:.3g} rad (at most {args.max_residual:g} x): a false minimum or a joint the '
        'model does not describe')
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    report = write_report(out, fit, recordings, nominal_path,
                          fitted_trace(fit, [head for head, _ in parts]), validations, refused)
    print('\n'.join(summary_lines(fit, validations)))
    if refused:
        print(f'identify: {refused}; no scenario file written ({report})', file=sys.stderr)
        return 1
    scenario_file = (out / 'identified.yaml').resolve()
    header = (f'# Identified by identify from {", ".join(str(p) for p in args.recordings)} '
              f'({args.model} model, nominal {nominal_path.name}); report.md has the intervals.\n'
              f'# Fixed at the nominal values: the plant entries not fitted (report.md).\n')
    scenario_file.write_text(header + yaml.safe_dump(scenario_document(fit, nominal),
                                                     sort_keys=False))
    sweep_file = out / 'sweep.yaml'
    count = max((SWEEP_COUNT,) + ((template.draws, template.certify) if template else ()))
    sweep_file.write_text('# The 95 % intervals of the identified parameters (report.md).\n'
                          + yaml.safe_dump(sweep_document(fit, scenario_file, count, bars),
                                           sort_keys=False))
    written = [scenario_file, sweep_file]
    if template is not None:
        tune_file = out / 'tune.yaml'
        document = {**read_yaml(args.tune, 'tune file'), 'sweep': sweep_file.name}
        tune_file.write_text(f'# The gains, trials and draws of {args.tune} over the identified '
                             f'joint: `tune {tune_file}`.\n'
                             + yaml.safe_dump(document, sort_keys=False,
                                              default_flow_style=None))
        written.append(tune_file)
    try:
        load_scenario(scenario_file)
        load_uncertainty_set(sweep_file)
        if template is not None:
            load_tune_file(out / 'tune.yaml')
    except ParameterError as err:
        print(f'identify: the written file is refused: {err}', file=sys.stderr)
        return 1
    print(f'wrote {", ".join(str(p) for p in written)}, {report}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
