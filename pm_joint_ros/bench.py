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


"""Benchmarks: what a control step, a simulated second and a SIL second cost. Not a test.

    bench [--quick] [--out DIR] [--section NAME ...]

Prints one table per section and writes ``bench.json`` with the machine described. Every
figure is the median over repeats, with the smallest and largest repeat as its spread; where
two things are compared, both are measured in the same run on the same inputs.

Sections, each a module of ``pm_joint_ros/benchmarks/`` that measures its rows and formats its
table:
* ``controller``: one control step, paper sizes and larger, and pd.
* ``compensator``: the paper's static NN2 against the same network solved, as a recurrent
  compensator must, for its fixed point ``u_dl = NN(u_dc - u_dl + u_dr, ...)`` at every step.
* ``offline``: simulated seconds per wall second of the offline simulation at 1 and 10 kHz.
* ``sweep``: run-steps per second of today's scalar ``simulate()`` (a study run) and of a sweep
  of random dead-zones in this process, on one Dask worker and on a worker per core, with the
  parallel speed-up of a pure-Python loop on the same workers beside it (the machine's ceiling);
  then scalar and batched runs side by side on one core for adaptive_inverse and adaptive_nn on
  the normalized and the physical plant.
* ``lockstep``: SIL real-time factor in simulated-time lockstep at 1 kHz, one process on a
  SingleThreadedExecutor, on the EventsExecutor, and two processes; the time of one control
  step split into controller, plant and the rest (executor, serialization, DDS).
* ``wall``: wall-clock mode at 500 Hz and 1 kHz, two processes, the physical joint: the
  commands' arrival rate and period error as seen by a listener.
* ``recorder``: the recorder process (``record``, its default topics) against the floor
  (``python -m pm_joint_ros.benchmarks.recorder_floor``: the same subscriptions, taking as the
  recorder takes, only counting) and the same floor taking one message per executor wake-up: a
  queue of 5000 per topic offered at once (how fast each works through it), and 1 kHz per
  topic, what a 1 kHz run offers, alone and beside two busy processes: messages kept of those
  offered.

Only lockstep, wall and recorder import rclpy, and only when they run: the other sections run
where ROS is not installed.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path
from typing import Dict, List, Optional, Sequence

from .benchmarks.harness import BenchRun, json_number, machine
from .core.scenarios import load_scenario, scenario_path

SCENARIO = 'case1_deadzone'
SECTIONS = ('controller', 'compensator', 'offline', 'sweep', 'lockstep', 'wall', 'recorder')


def run(sections: Sequence[str], quick: bool) -> Dict[str, object]:
    """The report: the machine, then the rows of every section asked, in the order of SECTIONS.

    A section's module is imported only here, when it runs.
    """
    report: Dict[str, object] = {'machine': machine(), 'scenario': SCENARIO, 'quick': quick}
    bench_run = BenchRun(load_scenario(scenario_path(SCENARIO)), quick, report)
    for name in SECTIONS:
        if name in sections:
            report[name] = section_module(name).measure(bench_run)
    return report


def section_module(name: str):
    """The module of section ``name``: ``pm_joint_ros.benchmarks.<name>``."""
    return importlib.import_module(f'{__package__}.benchmarks.{name}')


def format_report(report: Dict[str, object]) -> str:
    """The machine and the table of every section that ran, in Markdown."""
    lines: List[str] = ['machine: ' + ', '.join(f'{k} {v}' for k, v in report['machine'].items()),
                        '']
    for name in SECTIONS:
        if name in report:
            lines += section_module(name).table(report[name])
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='bench', description=__doc__.split('\n')[0])
    parser.add_argument('--quick', action='store_true',
                        help='3 repeats of 2 s instead of 7 of 10 s: a check, not a measurement')
    parser.add_argument('--out', type=Path, default=Path('results') / 'bench')
    parser.add_argument('--section', action='append', choices=SECTIONS,
                        help='run only this section (repeatable; default: all)')
    args = parser.parse_args(argv)
    report = run(args.section or SECTIONS, args.quick)
    print(format_report(report))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / 'bench.json'
    path.write_text(json.dumps(report, indent=2, default=json_number) + '\n')
    print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
