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

Each RECORDING is a bag or a run folder of ``sil --record`` / ``record`` (MCAP or sqlite3); only
``voltage_command`` and the measured ``joint_states`` are read. The first part of each is fitted
(output error, multiple shooting, docs/identification.md), the last ``--validation`` fraction is
held out. Writes to DIR ``identified.yaml`` (the nominal scenario file with the identified plant
and sensor: ``study``, ``sil``, ``sweep`` and the nodes take it as it is), ``sweep.yaml`` (each
fitted parameter uniform over its 95 % interval) and ``report.md`` with its figure. A fit whose
residual is more than ``--max-residual`` times the encoder's floor (a false minimum, or a joint
the model does not describe) writes only the report and ends with status 1; bad input
(a missing topic, too short, a command that never leaves the dead-zone) with status 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

import yaml

from .core.identification import (Structure, VALIDATION_WINDOW, fitted_trace, identify,
                                  scenario_document, sweep_document, validate)
from .core.parameters import ParameterError
from .core.scenarios import load_scenario, scenario_path
from .core.uncertainty import load_uncertainty_set
from .output.identification_report import summary_lines, write_report
from .ros.bag import BagError, read_recording

NOMINAL = {'normalized': 'case1_encoder', 'physical': 'physical_encoder'}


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
    args = parser.parse_args(argv)
    if not 0.0 <= args.validation <= 0.8:
        parser.error(f'--validation {args.validation}: expected a fraction from 0 to 0.8')
    try:
        nominal_path = scenario_path(args.nominal or NOMINAL[args.model])
        nominal = load_scenario(nominal_path)
        if nominal.plant['model'] != args.model:
            raise ParameterError(f"{nominal_path}: model is '{nominal.plant['model']}', "
                                 f'expected {args.model} (--model)')
        recordings = [read_recording(p) for p in args.recordings]
        parts = [rec.split(args.validation) for rec in recordings]
        fit = identify(Structure(args.model, nominal.plant), [head for head, _ in parts])
    except (ParameterError, BagError) as err:
        print(f'identify: {err}', file=sys.stderr)
        return 2
    validations = {tail.name: validate(fit, tail) for _, tail in parts
                   if len(tail.t) * tail.period >= VALIDATION_WINDOW}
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
    sweep_file.write_text('# The 95 % intervals of the identified parameters (report.md).\n'
                          + yaml.safe_dump(sweep_document(fit, scenario_file), sort_keys=False))
    try:
        load_scenario(scenario_file)
        load_uncertainty_set(sweep_file)
    except ParameterError as err:
        print(f'identify: the written file is refused: {err}', file=sys.stderr)
        return 1
    print(f'wrote {scenario_file}, {sweep_file}, {report}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
