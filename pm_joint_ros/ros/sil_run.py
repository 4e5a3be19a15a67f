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

"""One whole SIL run in this process: the nodes (or their processes), a monitor, a recorder.

What the ``sil`` command and the benchmarks share: ``run_sil`` starts the run, spins it on one
executor until its duration (or a stop request), drains the recorder, and returns what the
monitor saw over the topics.
"""
from __future__ import annotations

import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from ..core.run_samples import RunSamples
from ..core.scenarios import load_scenario
from ..core.stop_request import StopRequest, claim_stop_request
from .controller import ControllerNode
from .interface import UNSERVED_NODE, UNSERVED_OVERRIDES
from .monitor import SilMonitor
from .plant import PlantNode
from .processes import EXECUTORS, check_children, node_overrides, start_node, stop_children
from .recorder import RecorderNode
from .spinning import shut_down, spin_until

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

    With ``bag``, a recorder writes the run there (``storage`` mcap or sqlite3), and the monitor
    listens through it (``SilMonitor.on_raw``): the plant waits for it before the first step, the
    bag holds every message the metrics are computed from, and the run has one listener per
    topic, not two.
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
    overrides = node_overrides(time_mode, real_time_factor, subscribers=2)
    interrupted = False
    recorder: Optional[RecorderNode] = None
    stop = claim_stop_request()
    started = time.monotonic()
    try:
        monitor = SilMonitor(time_mode == 'sim', subscribe=bag is None, context=context)
        nodes.append(monitor)
        if bag is not None:
            recorder = RecorderNode(tap=monitor.on_raw, context=context, **UNSERVED_NODE,
                                    parameter_overrides=[
                                        Parameter('output', value=str(bag)),
                                        Parameter('storage', value=storage),
                                        *overrides['controller'], *UNSERVED_OVERRIDES])
            nodes.append(recorder)
        if processes:
            children.append(start_node('controller', scenario_file, overrides['controller'],
                                       domain_id))
            _spin_alone_until(executor, monitor, monitor.controller_is_up,
                              'the controller process', stop)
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
                recorder.drain()     # what its subscriptions still hold, into the bag
        finally:
            shut_down(executor, nodes, context)     # the recorder closes its bag here
            stop.uninstall()
    samples = monitor.samples
    samples.keep(expected)       # the run is its duration, though a process may go one further
    simulated = samples.instants() / scenario.control_rate
    return SilResult(samples, samples.metrics(), wall, simulated, interrupted,
                     dict(monitor.collector.counts))


def _spin_alone_until(executor, node: Node, condition, what: str, stop: StopRequest) -> None:
    """Spin ``node`` alone until ``condition()``; a stop request is a KeyboardInterrupt."""
    executor.add_node(node)
    up = spin_until(executor, lambda: condition() or stop.requested, STARTUP_TIMEOUT)
    executor.remove_node(node)
    if stop.requested:
        raise KeyboardInterrupt
    if not up:
        raise RuntimeError(f'{what} did not come up within {STARTUP_TIMEOUT:g} s')
