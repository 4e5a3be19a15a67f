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


"""The lockstep section: SIL real-time factor in simulated-time lockstep at 1 kHz.

Plant and controller in one process on a SingleThreadedExecutor and on the EventsExecutor, as
two processes, and ``sil`` itself without and with the recorder; the time of one control step
split into controller, plant and the rest (executor, serialization, DDS), and the floor: a bare
publish-to-callback round trip on the same executor.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Callable, Dict, List, NamedTuple, Optional, Tuple

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from ..core.model import advance
from ..core.parameters import build_plant
from ..core.scenarios import Scenario
from ..output.tables import spread_text
from ..ros.controller import ControllerNode
from ..ros.interface import keep_discovery_local, LATEST_QOS
from ..ros.plant import PlantNode
from ..ros.processes import EXECUTORS, node_overrides, start_node, stop_children
from ..ros.sil_run import run_sil
from ..ros.spinning import shut_down, spin_until
from .controller import step_rows
from .harness import bench_domain, BenchRun, repeat, STARTUP
from .listener import Listener


class CountingExecutor(SingleThreadedExecutor):
    """The SingleThreadedExecutor, counting the callbacks it hands out (callbacks per step)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.callbacks = 0

    def wait_for_ready_callbacks(self, *args, **kwargs):
        ready = super().wait_for_ready_callbacks(*args, **kwargs)
        self.callbacks += 1
        return ready


def _executor(kind: str, context: Context):
    return CountingExecutor(context=context) if kind == 'single' else \
        EXECUTORS[kind](context=context)


def lockstep_in_process(scenario: Scenario, seconds: float,
                        executor_kind: str) -> Tuple[float, Optional[float]]:
    """Real-time factor of plant and controller in this process, lockstep, no monitor.

    The nodes spin on ``EXECUTORS[executor_kind]`` of the entry script; also the callbacks per
    control step (None for the EventsExecutor, which runs them in C++).
    """
    context = Context()
    rclpy.init(args=['--ros-args', '--params-file', str(scenario.path)], context=context,
               domain_id=bench_domain())
    overrides = node_overrides('sim', 0.0, subscribers=1)
    executor = _executor(executor_kind, context)
    controller = ControllerNode(context=context, parameter_overrides=overrides['controller'])
    plant = PlantNode(context=context, parameter_overrides=overrides['plant'])
    try:
        executor.add_node(controller)
        executor.add_node(plant)
        spin_until(executor, lambda: plant.started, STARTUP)
        callbacks = getattr(executor, 'callbacks', None)
        start, end_ns = time.perf_counter(), int(seconds * 1e9)
        # spin_once: EventsExecutor.spin() is unsafe (docs/design.md §8)
        while plant.t_ns < end_ns:
            executor.spin_once(timeout_sec=0.1)
        steps = seconds * scenario.control_rate
        per_step = (executor.callbacks - callbacks) / steps if callbacks is not None else None
        return seconds / (time.perf_counter() - start), per_step
    finally:
        shut_down(executor, [plant, controller], context)


def round_trip_us(executor_kind: str, trips: int) -> float:
    """The floor: a bare publish-to-callback round trip between two nodes on one executor."""
    context = Context()
    rclpy.init(context=context, domain_id=bench_domain())
    ping, pong = Node('bench_ping', context=context), Node('bench_pong', context=context)
    executor = _executor(executor_kind, context)
    done = [0]
    to_pong = ping.create_publisher(Float64, 'bench_ping', LATEST_QOS)
    to_ping = pong.create_publisher(Float64, 'bench_pong', LATEST_QOS)
    pong.create_subscription(Float64, 'bench_ping', to_ping.publish, LATEST_QOS)

    def on_pong(msg: Float64) -> None:
        done[0] += 1
        to_pong.publish(msg)
    ping.create_subscription(Float64, 'bench_pong', on_pong, LATEST_QOS)
    try:
        executor.add_node(ping)
        executor.add_node(pong)
        spin_until(executor, lambda: to_pong.get_subscription_count() >= 1
                   and to_ping.get_subscription_count() >= 1, STARTUP)
        to_pong.publish(Float64(data=1.0))
        start = time.perf_counter()
        while done[0] < trips and time.perf_counter() - start < STARTUP:
            executor.spin_once(timeout_sec=0.1)
        return 1e6 * (time.perf_counter() - start) / max(done[0], 1)
    finally:
        shut_down(executor, [ping, pong], context)


def main_job_rtf(scenario: Scenario, seconds: float, record: bool) -> float:
    """Real-time factor of ``sil`` itself: both nodes, the monitor and, recording, the recorder."""
    with tempfile.TemporaryDirectory() as folder:
        result = run_sil(scenario.path, seconds, domain_id=bench_domain(),
                         bag=Path(folder) / 'bag' if record else None)
    return result.real_time_factor


def lockstep_two_processes(scenario: Scenario, seconds: float) -> float:
    """Real-time factor with plant and controller as processes; this one listens to /clock."""
    overrides = node_overrides('sim', 0.0, subscribers=1)
    listener = Listener(Clock, '/clock', LATEST_QOS)
    children = []
    try:
        children.append(start_node('controller', scenario.path, overrides['controller'],
                                   bench_domain()))
        children.append(start_node('plant', scenario.path, overrides['plant'], bench_domain()))
        if not listener.spin_until(lambda: listener.last is not None, STARTUP):
            raise RuntimeError('the plant process published no /clock')
        start, start_ns = time.perf_counter(), _clock_ns(listener.last)
        end_ns = start_ns + int(seconds * 1e9)    # from the first /clock this listener got
        if not listener.spin_until(lambda: _clock_ns(listener.last) >= end_ns,
                                   STARTUP + 100 * seconds):
            raise RuntimeError('the two-process lockstep run did not reach its end')
        simulated = (_clock_ns(listener.last) - start_ns) / 1e9
        return simulated / (time.perf_counter() - start)
    finally:
        stop_children(children)
        listener.close()


def _clock_ns(msg: Clock) -> int:
    return msg.clock.sec * 1_000_000_000 + msg.clock.nanosec


def plant_advance_us(scenario: Scenario, steps: int) -> float:
    """One control period of the plant (RK4 substeps), as the plant node calls it."""
    setup = build_plant(scenario.plant)
    dt = 1.0 / scenario.control_rate
    state = setup.initial_state
    start = time.perf_counter()
    for k in range(steps):
        state = advance(setup.plant, state, 1.0, k * dt, dt, setup.integration_step)
    return (time.perf_counter() - start) / steps * 1e6


class Case(NamedTuple):
    """A lockstep case: the measure of its real-time factor, the executor whose floor applies."""

    label: str
    executor: str
    measure: Callable[[], float]
    counted: List[float]    # the callbacks per step ``measure`` counted (none: not counted)


def lockstep_rows(scenario: Scenario, repeats: int, seconds: float,
                  controller_us: float) -> List[Dict[str, object]]:
    """Every case's real-time factor and its step split against the floor of its executor."""
    plant_us = plant_advance_us(scenario, 2000)
    floors = {kind: round_trip_us(kind, 2000) for kind in ('single', 'events')}

    def in_process(label: str, kind: str) -> Case:
        counted: List[float] = []

        def measure() -> float:
            rtf, per_step = lockstep_in_process(scenario, seconds, kind)
            if per_step is not None:
                counted.append(per_step)
            return rtf
        return Case(label, kind, measure, counted)
    cases = (in_process('nodes, one process, SingleThreadedExecutor', 'single'),
             in_process('nodes, one process, EventsExecutor (spin_once)', 'events'),
             Case('nodes, two processes (SingleThreadedExecutor each)', 'single',
                  lambda: lockstep_two_processes(scenario, seconds), []),
             Case('sil: nodes and monitor (SingleThreadedExecutor)', 'single',
                  lambda: main_job_rtf(scenario, seconds, record=False), []),
             Case('sil --record: the main job, with the recorder', 'single',
                  lambda: main_job_rtf(scenario, seconds, record=True), []))
    rows = []
    for label, kind, measure, counted in cases:
        try:
            rtf = repeat(measure, repeats)
        except Exception as err:          # an executor that fails is a result, not a crash
            rows.append({'case': label, 'error': f'{type(err).__name__}: {err}'})
            continue
        step_us = 1e6 / (rtf['median'] * scenario.control_rate)
        rows.append({'case': label, 'real_time_factor': rtf, 'step_us': step_us,
                     'callbacks_per_step': float(np.median(counted)) if counted else None,
                     'floor_round_trip_us': floors[kind],
                     'controller_us': controller_us, 'plant_us': plant_us,
                     'rest_us': step_us - controller_us - plant_us})
    return rows


def measure(run: BenchRun) -> List[Dict[str, object]]:
    """The lockstep rows, with the controller section's paper-size step if it ran before."""
    keep_discovery_local()
    controller = run.report['controller'] if 'controller' in run.report else \
        step_rows(run.scenario, 3, 2000)
    return lockstep_rows(run.scenario, run.slow_repeats, run.seconds / 2,
                         controller[0]['step_us']['median'])


def table(rows: List[Dict[str, object]]) -> List[str]:
    lines = ['| SIL lockstep, 1 kHz | real-time factor | µs per step | callbacks per step | '
             'floor: bare round trip, µs | step / floor | controller | plant | '
             'rest (executor, messages) |', '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        if 'error' in r:
            lines.append(f"| {r['case']} | {r['error']} | | | | | | | |")
        else:
            per_step = r['callbacks_per_step']
            lines.append(f"| {r['case']} | {spread_text(r['real_time_factor'])} | "
                         f"{r['step_us']:.0f} | "
                         f"{'-' if per_step is None else format(per_step, '.2f')} | "
                         f"{r['floor_round_trip_us']:.0f} | "
                         f"{r['step_us'] / r['floor_round_trip_us']:.2f} | "
                         f"{r['controller_us']:.1f} | {r['plant_us']:.1f} | "
                         f"{r['rest_us']:.0f} |")
    return lines + ['']
