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

from .core.stop_request import StopRequest, claim_stop_request, stop_early

if __name__ == '__main__':
    stop_early()     # a signal during the imports below (a second) is a stop too

import argparse  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Callable, Dict, List, Optional, Sequence  # noqa: E402

import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import ExternalShutdownException  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402

from .core.parameters import ParameterError  # noqa: E402
from .core.run_samples import RunSamples  # noqa: E402
from .core.scenarios import load_scenario, scenario_path  # noqa: E402
from .output.report import folder_listing, write_run_folder  # noqa: E402
from .output.tables import format_table  # noqa: E402
from .ros.bag import STORAGES  # noqa: E402
from .ros.controller import ControllerNode  # noqa: E402
from .ros.interface import keep_discovery_local  # noqa: E402
from .ros.monitor import SilMonitor  # noqa: E402
from .ros.plant import PlantNode  # noqa: E402
from .ros.processes import EXECUTORS, check_children, node_overrides  # noqa: E402
from .ros.processes import start_node, stop_children  # noqa: E402
from .ros.recorder import RecorderNode  # noqa: E402

STARTUP_TIMEOUT = 30.0    # s of wall time for the nodes to find each other


@dataclass
class SilResult:
    samples: RunSamples
    metrics: Dict[str, object]
    wall_time: float
    simulated_time: float
    interrupted: bool = False
    counts: Dict[str, int] = field(default_factory=dict)   # messages the monitor got per topic

    @property
    def real_time_factor(self) -> float:
        return self.simulated_time / self.wall_time if self.wall_time > 0 else float('nan')


def run_sil(scenario_file: Path, duration: float, *, time_mode: str = 'sim',
            processes: bool = False, real_time_factor: float = 0.0,
            domain_id: Optional[int] = None,
            progress: Optional[Callable[[float, float], None]] = None,
            bag: Optional[Path] = None, storage: str = 'mcap',
            executor_kind: str = 'single') -> SilResult:
    """One whole run; returns what the monitor saw.

    SIGINT (Ctrl-C) or SIGTERM ends it with the results so far.

    With ``bag``, a recorder writes the run there (``storage`` mcap or sqlite3); the plant
    then waits for it as a third listener before the first step, so the bag holds every message.
    ``executor_kind`` 'events' spins this process's nodes on rclpy's EventsExecutor (through
    ``spin_once``: its ``spin`` is unsafe, docs/design.md §8) instead of the
    SingleThreadedExecutor.
    """
    scenario = load_scenario(scenario_file)
    expected = int(round(duration * scenario.control_rate))
    context = Context()
    rclpy.init(args=['--ros-args', '--params-file', str(scenario_file)], context=context,
               domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
    executor = EXECUTORS[executor_kind](context=context)
    nodes: List[Node] = []
    children: List[subprocess.Popen] = []
    overrides = node_overrides(time_mode, real_time_factor, subscribers=3 if bag else 2)
    interrupted = False
    recorder: Optional[RecorderNode] = None
    stop = claim_stop_request()
    started = time.monotonic()
    try:
        monitor = SilMonitor(time_mode == 'sim', context=context)
        nodes.append(monitor)
        if bag is not None:
            recorder = RecorderNode(context=context, parameter_overrides=[
                Parameter('output', value=str(bag)), Parameter('storage', value=storage),
                *overrides['controller']])
            nodes.append(recorder)
        if processes:
            children.append(start_node('controller', scenario_file, overrides['controller'],
                                       domain_id))
            _spin_until(executor, monitor, monitor.controller_is_up, 'the controller process',
                        stop)
            children.append(start_node('plant', scenario_file, overrides['plant'], domain_id))
        else:
            nodes.append(ControllerNode(context=context,
                                        parameter_overrides=overrides['controller']))
            nodes.append(PlantNode(context=context, parameter_overrides=overrides['plant']))
        for node in nodes:
            executor.add_node(node)
        started = time.monotonic()
        last_report = 0.0
        while monitor.samples.instants() < expected and not stop.requested:
            executor.spin_once(timeout_sec=0.1)
            check_children(children)
            simulated = monitor.samples.instants() / scenario.control_rate
            if progress is not None and simulated - last_report >= 1.0:
                last_report = simulated
                progress(simulated, time.monotonic() - started)
            if time_mode == 'wall' and time.monotonic() - started > duration + STARTUP_TIMEOUT:
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        interrupted = True
    finally:
        wall = time.monotonic() - started
        interrupted = interrupted or stop.requested
        try:
            stop_children(children)
            if recorder is not None and context.ok():
                _drain(executor, nodes, monitor, recorder)
        finally:
            executor.shutdown()
            for node in nodes:
                node.destroy_node()     # the recorder closes its bag here
            rclpy.try_shutdown(context=context)
            stop.uninstall()
    samples = monitor.samples
    samples.keep(expected)       # the run is its duration, though a process may go one further
    simulated = samples.instants() / scenario.control_rate
    return SilResult(samples, samples.metrics(), wall, simulated, interrupted,
                     dict(monitor.collector.counts))


def _drain(executor, nodes: Sequence[Node], monitor: SilMonitor,
           recorder: RecorderNode) -> None:
    """Stop the run's producers, then spin until the recorder has what the monitor has.

    Both listen reliably, so once their counts agree and nothing new arrives for a spin, the
    bag holds exactly the messages the metrics were computed from.
    """
    for node in nodes:
        if node is not monitor and node is not recorder:
            executor.remove_node(node)
    deadline = time.monotonic() + STARTUP_TIMEOUT
    seen = None
    while time.monotonic() < deadline:
        recorded = recorder.bag.counts()
        counts = {topic: (n, recorded.get(recorder.resolve_topic_name(topic), 0))
                  for topic, n in monitor.collector.counts.items()}
        if counts == seen and all(live == kept for live, kept in counts.values()):
            return
        seen = counts
        executor.spin_once(timeout_sec=0.05)


def _spin_until(executor, node: Node, condition, what: str, stop: StopRequest) -> None:
    executor.add_node(node)
    deadline = time.monotonic() + STARTUP_TIMEOUT
    while not condition():
        if stop.requested:
            raise KeyboardInterrupt
        if time.monotonic() > deadline:
            raise RuntimeError(f'{what} did not come up within {STARTUP_TIMEOUT:g} s')
        executor.spin_once(timeout_sec=0.05)
    executor.remove_node(node)


def main(argv: Optional[Sequence[str]] = None) -> int:
    stop_early()     # claimed by run_sil: a signal from now on ends the run with 130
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
    row = {'scenario': scenario.name, 'controller': str(scenario.controller['law']),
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
