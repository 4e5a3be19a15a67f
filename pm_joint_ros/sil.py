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

"""Entry script: a whole SIL run of a scenario, plant and controller over real ROS 2 topics.

    sil SCENARIO.yaml [--duration SECONDS] [--out DIR] [--processes] [--time-mode sim|wall]
        [--real-time-factor X] [--record [--storage mcap|sqlite3]]

By default plant and controller run in this process on one SingleThreadedExecutor, in simulated
time, in lockstep, as fast as they go; ``--processes`` starts each as its own process, as a launch
file would. A monitor node listens to the topics; at the end (or on Ctrl-C or SIGTERM, with the
results so far) the metrics of docs/design.md §5, computed from what went over the topics, are
printed and the run folder is written: ``metrics.json``, ``figures/run.png``, ``report.md`` and,
with ``--record``, the bag ``bag/`` that a recorder node wrote during the run.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

from .core.stop_request import claim_stop_request, stop_early


def main(argv: Optional[Sequence[str]] = None) -> int:
    stop_early()     # claimed by run_sil: a signal from now on ends the run with 130
    # After stop_early, on purpose: these take about a second (rclpy, numpy, matplotlib), and the
    # console script imports this module before it calls main.
    from .core.parameters import ParameterError
    from .core.scenarios import load_scenario, scenario_path
    from .core.study_runs import FILE, row_name
    from .output.report import folder_listing, write_run_folder
    from .output.tables import format_table
    from .ros.bag import STORAGES
    from .ros.interface import keep_discovery_local
    from .ros.processes import EXECUTORS
    from .ros.sil_run import run_sil
    parser = argparse.ArgumentParser(prog='sil', description=__doc__.split('\n')[0])
    parser.add_argument('scenario', help='scenario file, or the name of one in config/')
    parser.add_argument('--duration', type=float, default=20.0, help='simulated seconds')
    parser.add_argument('--out', type=Path, default=None,
                        help='output folder (default: results/sil/SCENARIO)')
    parser.add_argument('--processes', action='store_true',
                        help='plant and controller each in its own process')
    parser.add_argument('--time-mode', choices=('sim', 'wall'), default='sim')
    parser.add_argument('--real-time-factor', type=float, default=0.0,
                        help='sim mode: simulated seconds per wall second (0: as fast as it goes)')
    parser.add_argument('--executor', choices=tuple(EXECUTORS), default='single',
                        help='executor of the nodes in this process: SingleThreadedExecutor, '
                        'or the faster experimental EventsExecutor')
    parser.add_argument('--record', action='store_true', help='record the run to OUT/bag')
    parser.add_argument('--storage', choices=tuple(STORAGES), default='mcap',
                        help='bag storage with --record (default: mcap)')
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error('--duration must be > 0')
    keep_discovery_local()
    path = scenario_path(args.scenario)
    try:
        scenario = load_scenario(path)
    except ParameterError as err:
        print(f'sil: {err}', file=sys.stderr)
        return 2
    out = args.out or Path('results') / 'sil' / scenario.name
    bag = out / 'bag' if args.record else None
    if bag is not None and bag.exists():
        print(f'sil: {bag} exists already; remove it or choose another --out', file=sys.stderr)
        return 2

    def progress(simulated: float, wall: float) -> None:
        print(f'\r  t = {simulated:5.1f} / {args.duration:g} s   '
              f'{simulated / wall if wall else 0:5.2f}x real time', end='', file=sys.stderr,
              flush=True)

    try:
        result = run_sil(path, args.duration, time_mode=args.time_mode,
                         processes=args.processes, real_time_factor=args.real_time_factor,
                         progress=progress, bag=bag, storage=args.storage,
                         executor_kind=args.executor)
    except (ParameterError, RuntimeError) as err:
        print(f'\nsil: {err}', file=sys.stderr)
        return 2
    late = claim_stop_request()    # a signal while the folder is written: finish it, then 130
    print(file=sys.stderr)
    row = {'scenario': scenario.name, 'controller': row_name(scenario, FILE),
           'gains': 'file', 'control_rate': scenario.control_rate,
           'duration': result.simulated_time,
           **result.metrics}
    summary = (f"{'interrupted: ' if result.interrupted else ''}{result.simulated_time:g} s "
               f'simulated in {result.wall_time:.1f} s ({result.real_time_factor:.2f}x real time)')
    options = {'duration': args.duration, 'time_mode': args.time_mode,
               'real_time_factor': args.real_time_factor, 'processes': args.processes,
               'record': args.record, **({'storage': args.storage} if args.record else {})}
    write_run_folder(out, row, result.samples.trace(), scenario, options, summary + '.', bag)
    print(format_table([row]))
    print(f'\n{summary}. Run folder {out}/:\n{folder_listing(out)}')
    late.uninstall()
    return 130 if result.interrupted or late.requested else 0


if __name__ == '__main__':
    sys.exit(main())
