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

Sections:
* ``controller``: one control step (``ControlLaw.step``), paper sizes and larger, and pd.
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
* ``recorder``: the recorder process (``record``, its seven default topics) against the floor
  (a process with the same subscriptions that only counts, taking as the recorder takes) and
  the same floor taking one message per executor wake-up: a queue of 5000 per topic offered at
  once (how fast each works through it), and 1 kHz per topic, the 7000 messages per second of a
  1 kHz run, alone and beside two busy processes: messages kept of those offered.
"""
from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from .core.control_law import ControlLaw
from .core.model import advance
from .core.network import sigmoid
from .core.parameters import build_controller, build_plant, build_reference
from .core.scenarios import Scenario, load_scenario, scenario_path
from .core.simulation import simulate
from .core.study_runs import run as study_run
from .core.sweep_runs import local_cluster, run_chunk, run_dask, run_local, spin
from .core.uncertainty import Distribution, UncertaintySet
from .output.tables import spread_text
from .ros.controller import ControllerNode
from .ros.interface import LATEST_QOS, STREAM_QOS, VOLTAGE_COMMAND, keep_discovery_local
from .ros.plant import PlantNode
from .ros.processes import EXECUTORS, node_overrides, start_node, stop_children
from .ros.sil_run import run_sil

SCENARIO = 'case1_deadzone'
WALL_SCENARIO = 'physical'      # at rest on 0 V: late periods cannot make it run away
SECTIONS = ('controller', 'compensator', 'offline', 'sweep', 'lockstep', 'wall', 'recorder')
FIXED_POINT_TOLERANCE = 1e-9    # V, |u_dl(i+1) - u_dl(i)| that ends the fixed-point iteration
FIXED_POINT_MAX_ITERATIONS = 1000


def spread(values: Sequence[float]) -> Dict[str, float]:
    """Median of the repeats and their range."""
    return {'median': float(np.median(values)), 'min': float(np.min(values)),
            'max': float(np.max(values)), 'repeats': len(values)}


def repeat(measure: Callable[[], float], repeats: int) -> Dict[str, float]:
    return spread([measure() for _ in range(repeats)])


def machine() -> Dict[str, object]:
    """CPU, cores, Python, numpy and rclpy versions: what the numbers were measured on."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    try:
        rclpy_version = importlib.metadata.version('ros-jazzy-rclpy')
    except importlib.metadata.PackageNotFoundError:
        rclpy_version = 'system'
    return {'cpu': cpu, 'cores': os.cpu_count(), 'python': platform.python_version(),
            'numpy': np.__version__, 'rclpy': rclpy_version, 'platform': platform.platform()}


def closed_loop_inputs(scenario: Scenario, seconds: float):
    """A real closed-loop run, as inputs for step timings.

    The controller as it ended, the result (trace) and the reference at every control instant.
    """
    controller = build_controller(scenario.controller)
    reference = build_reference(scenario.controller)
    result = simulate(build_plant(scenario.plant), controller, reference, scenario.control_rate,
                      seconds)
    refs = [reference.sample(t) for t in result.trace['t']]
    return controller, result, refs


# controller --------------------------------------------------------------------------------
CONTROLLER_CASES = (('adaptive_nn, n = 11, m = 21 (paper)', 'adaptive_nn', 11, 21),
                    ('adaptive_nn, n = 50, m = 100', 'adaptive_nn', 50, 100),
                    ('pd', 'pd', 11, 21))


def bench_controller(scenario: Scenario, repeats: int, steps: int) -> List[Dict[str, object]]:
    _, result, refs = closed_loop_inputs(scenario, steps / scenario.control_rate)
    y1, y2 = result.trace['y1'], result.trace['y2']
    dt = 1.0 / scenario.control_rate
    rows = []
    for label, law, n, m in CONTROLLER_CASES:
        controller = build_controller({**scenario.controller, 'law': law,
                                       'hidden_dynamics': n, 'hidden_compensator': m})

        def measure(controller: ControlLaw = controller) -> float:
            controller.reset()
            start = time.perf_counter()
            for k in range(y1.size):
                controller.step(y1[k], y2[k], refs[k], dt)
            return (time.perf_counter() - start) / y1.size * 1e6
        rows.append({'case': label, 'step_us': repeat(measure, repeats)})
    return rows


# compensator -------------------------------------------------------------------------------
def nn2_output(w_b: np.ndarray, v_b: np.ndarray, y_in: np.ndarray) -> float:
    """u_dl = V_b^T Psi(W_b^T Y2), with the bias unit of Psi (16)."""
    return float(np.dot(v_b[:-1], sigmoid(np.dot(y_in, w_b)))) + float(v_b[-1])


def fixed_point_output(w_b: np.ndarray, v_b: np.ndarray, y_in: np.ndarray, u_dc: float,
                       u_dr: float, start: float) -> tuple:
    """The recurrent compensator: solve u_dl = NN(u_dc - u_dl + u_dr, ...) by iteration.

    ``y_in`` is Y2 with its first entry to be replaced by the applied command; iteration starts
    from ``start`` (the previous step's solution). Returns (u_dl, iterations, converged).
    """
    y_rec = y_in.copy()
    u_dl = start
    for iteration in range(1, FIXED_POINT_MAX_ITERATIONS + 1):
        y_rec[0] = u_dc - u_dl + u_dr
        new = nn2_output(w_b, v_b, y_rec)
        if abs(new - u_dl) < FIXED_POINT_TOLERANCE:
            return new, iteration, True
        u_dl = new
    return u_dl, FIXED_POINT_MAX_ITERATIONS, False


def compensator_inputs(scenario: Scenario, seconds: float):
    """NN2's weights after ``seconds`` of the paper's scenario and its inputs at every step."""
    controller, result, _ = closed_loop_inputs(scenario, seconds)
    gains, trace = controller.gains, result.trace
    norms = float(np.linalg.norm(controller.w_b) + np.linalg.norm(controller.v_b))
    inputs = np.column_stack([trace['u_dc'], trace['r'] / gains.alpha,
                              np.full(trace['r'].size, gains.xi), np.full(trace['r'].size, norms),
                              np.ones(trace['r'].size)])
    return controller.w_b, controller.v_b, inputs, trace['u_dc'], trace['u_dr']


def bench_compensator(scenario: Scenario, repeats: int, seconds: float) -> Dict[str, object]:
    w_b, v_b, inputs, u_dc, u_dr = compensator_inputs(scenario, seconds)
    rows = [inputs[k] for k in range(inputs.shape[0])]
    iterations: List[int] = []
    failures = [0]

    def static() -> float:
        start = time.perf_counter()
        for y_in in rows:
            nn2_output(w_b, v_b, y_in)
        return (time.perf_counter() - start) / len(rows) * 1e6

    def recurrent() -> float:
        iterations.clear()
        failures[0] = 0
        u_dl = 0.0
        start = time.perf_counter()
        for k, y_in in enumerate(rows):
            u_dl, count, converged = fixed_point_output(w_b, v_b, y_in, u_dc[k], u_dr[k], u_dl)
            iterations.append(count)
            failures[0] += not converged
        return (time.perf_counter() - start) / len(rows) * 1e6
    static_us, recurrent_us = [], []
    for _ in range(repeats):          # interleaved: both sides see the same machine state
        static_us.append(static())
        recurrent_us.append(recurrent())
    return {'static_us': spread(static_us), 'fixed_point_us': spread(recurrent_us),
            'iterations_median': float(np.median(iterations)),
            'iterations_max': int(np.max(iterations)), 'not_converged': failures[0],
            'steps': len(rows), 'weights_after_s': seconds}


# offline -----------------------------------------------------------------------------------
def bench_offline(scenario: Scenario, repeats: int, seconds: float) -> List[Dict[str, object]]:
    rows = []
    for rate in (1000.0, 10000.0):
        def measure(rate: float = rate) -> float:
            controller = build_controller(scenario.controller)
            start = time.perf_counter()
            simulate(build_plant(scenario.plant), controller,
                     build_reference(scenario.controller), rate, seconds)
            return seconds / (time.perf_counter() - start)
        rows.append({'control_rate': rate, 'simulated_s_per_wall_s': repeat(measure, repeats)})
    return rows


def plant_advance_us(scenario: Scenario, steps: int) -> float:
    """One control period of the plant (RK4 substeps), as the plant node calls it."""
    setup = build_plant(scenario.plant)
    dt = 1.0 / scenario.control_rate
    state = setup.initial_state
    start = time.perf_counter()
    for k in range(steps):
        state = advance(setup.plant, state, 1.0, k * dt, dt, setup.integration_step)
    return (time.perf_counter() - start) / steps * 1e6


# sweep -------------------------------------------------------------------------------------
SWEEP_CONTROLLER = 'adaptive_inverse:inverse'
SPIN_ITERATIONS = 10_000_000    # about 0.4 s of a pure-Python loop per task
# the batched core against scalar runs, per plant form and law
BATCHED_CASES = (('case1_deadzone', 'adaptive_inverse:inverse'),
                 ('case1_deadzone', 'adaptive_nn:default'),
                 ('physical', 'adaptive_inverse:inverse_valve'),
                 ('physical', 'adaptive_nn:default'))


def bench_uncertainty_set(scenario: Scenario, runs: int, seconds: float,
                          controller: str = SWEEP_CONTROLLER) -> UncertaintySet:
    """The study's random dead-zones on ``scenario``, ``runs`` of ``seconds``, as a sweep."""
    ranges = (('deadzone_lower', (-5.0, -1.0)), ('deadzone_upper', (1.0, 6.0)),
              ('slope_lower', (0.5, 1.5)), ('slope_upper', (0.5, 1.5)))
    return UncertaintySet(Path('bench'), scenario, controller, runs, 1, seconds, {},
                          tuple(Distribution(n, 'uniform', r) for n, r in ranges))


def bench_batched(repeats: int, runs: int, seconds: float) -> List[Dict[str, object]]:
    """Run-steps per second of a sweep's runs one at a time and as one batch, per case.

    Per BATCHED_CASES: a chunk of one run (the scalar ``simulate`` and its row) and a chunk of
    ``runs`` random dead-zones (``simulate_batch``, B = runs, and their rows), the two
    alternating within each repeat.
    """
    report = []
    for name, controller in BATCHED_CASES:
        scenario = load_scenario(scenario_path(name))
        uset = bench_uncertainty_set(scenario, runs, seconds, controller)
        steps = int(round(seconds * scenario.control_rate))
        scalar: List[float] = []
        batched: List[float] = []
        for _ in range(repeats):
            scalar.append(steps / _timed(lambda: run_chunk(uset, [0])))
            batched.append(runs * steps / _timed(lambda: run_chunk(uset, list(range(runs)))))
        report.append({'scenario': name, 'controller': controller, 'runs': runs,
                       'seconds_per_run': seconds, 'scalar': spread(scalar),
                       'batched': spread(batched),
                       'ratio': float(np.median(batched) / np.median(scalar))})
    return report


def _timed(work: Callable[[], object]) -> float:
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def bench_sweep(scenario: Scenario, repeats: int, runs: int, seconds: float) -> Dict[str, object]:
    """Run-steps per second: scalar simulate(), the sweep here, on 1 worker and on every core.

    The sweep in this process runs its runs one by one (scalar, chunks of 1) and as one batch
    (the batched core, B = runs); on the workers, in batches of runs / workers. Beside them,
    the speed-up of a pure-Python loop (two tasks per core) on the same workers: the machine's
    ceiling. The clusters are started (and their workers warmed by one run) before the timing.
    """
    from distributed import Client
    uset = bench_uncertainty_set(scenario, runs, seconds)
    steps = int(round(seconds * scenario.control_rate))
    ids = list(range(runs))
    cores = os.cpu_count() or 1
    one_scenario, _ = uset.scenario_of(0)
    report: Dict[str, object] = {
        'runs': runs, 'seconds_per_run': seconds, 'controller': SWEEP_CONTROLLER,
        'cores': cores, 'spin_iterations': SPIN_ITERATIONS,
        'scalar_simulate': repeat(lambda: steps / _timed(
            lambda: study_run(one_scenario, SWEEP_CONTROLLER, seconds)), repeats),
        'sweep_local': repeat(lambda: (runs // 8) * steps / _timed(
            lambda: [r for c in run_local(uset, ids[:runs // 8], 1) for r in c]), 1),
        'sweep_local_batched': repeat(lambda: runs * steps / _timed(
            lambda: [r for c in run_local(uset, ids, runs) for r in c]), repeats)}
    spin_seconds: Dict[int, Dict[str, float]] = {}
    for workers in sorted({1, cores}):
        started = time.perf_counter()
        cluster = local_cluster(workers)
        client = Client(cluster)
        try:
            client.gather(client.map(run_chunk, [uset] * workers, [[0]] * workers, pure=False))
            report[f'cluster_start_s_{workers}'] = time.perf_counter() - started
            chunk = max(1, runs // workers)
            report[f'sweep_workers_{workers}'] = repeat(lambda: runs * steps / _timed(
                lambda: [r for c in run_dask(uset, ids, chunk, client=client) for r in c]),
                repeats)
            spin_seconds[workers] = repeat(lambda: _timed(lambda: client.gather(client.map(
                spin, [SPIN_ITERATIONS] * (2 * cores), pure=False))), repeats)
        finally:
            client.close()
            cluster.close()
    report['spin_s_1'], report[f'spin_s_{cores}'] = spin_seconds[1], spin_seconds[cores]
    report['spin_speedup'] = spin_seconds[1]['median'] / spin_seconds[cores]['median']
    report['sweep_speedup'] = report[f'sweep_workers_{cores}']['median'] \
        / report['sweep_workers_1']['median']
    report['batched'] = bench_batched(repeats, min(runs, 100), seconds)
    return report


# SIL ---------------------------------------------------------------------------------------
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
               domain_id=_bench_domain())
    overrides = node_overrides('sim', 0.0, subscribers=1)
    executor = _executor(executor_kind, context)
    controller = ControllerNode(context=context, parameter_overrides=overrides['controller'])
    plant = PlantNode(context=context, parameter_overrides=overrides['plant'])
    try:
        executor.add_node(controller)
        executor.add_node(plant)
        while not plant.started:
            executor.spin_once(timeout_sec=0.01)
        callbacks = getattr(executor, 'callbacks', None)
        start, end_ns = time.perf_counter(), int(seconds * 1e9)
        # spin_once: EventsExecutor.spin() is unsafe (docs/design.md §8)
        while plant.t_ns < end_ns:
            executor.spin_once(timeout_sec=0.1)
        steps = seconds * scenario.control_rate
        per_step = (executor.callbacks - callbacks) / steps if callbacks is not None else None
        return seconds / (time.perf_counter() - start), per_step
    finally:
        executor.shutdown()
        plant.destroy_node()
        controller.destroy_node()
        rclpy.try_shutdown(context=context)


def round_trip_us(executor_kind: str, trips: int) -> float:
    """The floor: a bare publish-to-callback round trip between two nodes on one executor."""
    context = Context()
    rclpy.init(context=context, domain_id=_bench_domain())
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
        deadline = time.monotonic() + STARTUP
        while (to_pong.get_subscription_count() < 1 or to_ping.get_subscription_count() < 1) \
                and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        to_pong.publish(Float64(data=1.0))
        start = time.perf_counter()
        while done[0] < trips and time.perf_counter() - start < STARTUP:
            executor.spin_once(timeout_sec=0.1)
        return 1e6 * (time.perf_counter() - start) / max(done[0], 1)
    finally:
        executor.shutdown()
        ping.destroy_node()
        pong.destroy_node()
        rclpy.try_shutdown(context=context)


def main_job_rtf(scenario: Scenario, seconds: float, record: bool) -> float:
    """Real-time factor of ``sil`` itself: both nodes, the monitor and, recording, the recorder."""
    with tempfile.TemporaryDirectory() as folder:
        result = run_sil(scenario.path, seconds, domain_id=_bench_domain(),
                         bag=Path(folder) / 'bag' if record else None)
    return result.real_time_factor


class _Listener:
    """A node in this process that notes when each message of one topic arrives."""

    def __init__(self, msg_type, topic: str, qos) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=_bench_domain())
        self.node = Node('bench_listener', context=self.context)
        self.arrivals: List[float] = []
        self.last = None
        self.node.create_subscription(msg_type, topic, self._on_message, qos)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_message(self, msg) -> None:
        self.arrivals.append(time.perf_counter())
        self.last = msg

    def spin_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _bench_domain() -> int:
    return int(os.environ.get('ROS_DOMAIN_ID', '42'))


STARTUP = 60.0   # s of wall time for child processes to come up and connect


def lockstep_two_processes(scenario: Scenario, seconds: float) -> float:
    """Real-time factor with plant and controller as processes; this one listens to /clock."""
    overrides = node_overrides('sim', 0.0, subscribers=1)
    listener = _Listener(Clock, '/clock', LATEST_QOS)
    children = []
    try:
        children.append(start_node('controller', scenario.path, overrides['controller'],
                                   _bench_domain()))
        children.append(start_node('plant', scenario.path, overrides['plant'], _bench_domain()))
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


def bench_lockstep(scenario: Scenario, repeats: int, seconds: float,
                   controller_us: Optional[float]) -> List[Dict[str, object]]:
    rows = []
    plant_us = plant_advance_us(scenario, 2000)
    controller_us = controller_us if controller_us is not None else \
        bench_controller(scenario, 3, 2000)[0]['step_us']['median']
    floors = {kind: round_trip_us(kind, 2000) for kind in ('single', 'events')}
    counted: Dict[str, List[float]] = {}

    def in_process(kind: str) -> Callable[[], float]:
        def measure() -> float:
            rtf, per_step = lockstep_in_process(scenario, seconds, kind)
            if per_step is not None:
                counted.setdefault(kind, []).append(per_step)
            return rtf
        return measure
    cases = (('nodes, one process, SingleThreadedExecutor', 'single', in_process('single')),
             ('nodes, one process, EventsExecutor (spin_once)', 'events', in_process('events')),
             ('nodes, two processes (SingleThreadedExecutor each)', 'single',
              lambda: lockstep_two_processes(scenario, seconds)),
             ('sil: nodes and monitor (SingleThreadedExecutor)', 'single',
              lambda: main_job_rtf(scenario, seconds, record=False)),
             ('sil --record: the main job, with the recorder', 'single',
              lambda: main_job_rtf(scenario, seconds, record=True)))
    for label, kind, measure in cases:
        try:
            rtf = repeat(measure, repeats)
        except Exception as err:          # an executor that fails is a result, not a crash
            rows.append({'case': label, 'error': f'{type(err).__name__}: {err}'})
            continue
        step_us = 1e6 / (rtf['median'] * scenario.control_rate)
        per_step = counted.pop(kind, None) if measure.__name__ == 'measure' else None
        rows.append({'case': label, 'real_time_factor': rtf, 'step_us': step_us,
                     'callbacks_per_step': float(np.median(per_step)) if per_step else None,
                     'floor_round_trip_us': floors[kind],
                     'controller_us': controller_us, 'plant_us': plant_us,
                     'rest_us': step_us - controller_us - plant_us})
    return rows


# The floor of the wall-clock section: a bare rclpy timer publishing at the rate, in its process
BARE_TIMER = """
import sys, rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Float64
rclpy.init()
node = rclpy.create_node('bench_bare_timer')
publisher = node.create_publisher(Float64, 'bench_bare_timer', 1000)
node.create_timer(1.0 / float(sys.argv[1]), lambda: publisher.publish(Float64()))
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
"""


def _arrivals(topic: str, start: Callable[[], List[subprocess.Popen]], seconds: float,
              what: str) -> np.ndarray:
    """Arrival times at a listener in this process of ``seconds`` of a topic's messages."""
    listener = _Listener(Float64, topic, STREAM_QOS)
    children: List[subprocess.Popen] = []
    try:
        children += start()
        if not listener.spin_until(lambda: len(listener.arrivals) > 0, STARTUP):
            raise RuntimeError(f'{what} published no {topic}')
        first = listener.arrivals[-1]
        listener.spin_until(lambda: listener.arrivals[-1] - first >= seconds, seconds + STARTUP)
    finally:
        stop_children(children)
        listener.close()
    return np.array([t for t in listener.arrivals if t >= first])


def wall_run(scenario: Scenario, rate: float, seconds: float) -> Dict[str, float]:
    """Two processes in wall-clock time; command arrival times at a listener in this one.

    Beside it, the same for a bare rclpy timer at the rate in its own process: the floor.
    """
    rate_override = [Parameter('control_rate', value=rate)]
    env = {**os.environ, 'ROS_DOMAIN_ID': str(_bench_domain())}
    bare = _arrivals('bench_bare_timer', lambda: [subprocess.Popen(
        [sys.executable, '-c', BARE_TIMER, str(rate)], env=env, start_new_session=True)],
        seconds, 'the bare timer')
    arrivals = _arrivals(VOLTAGE_COMMAND, lambda: [
        start_node('plant', scenario.path, rate_override, _bench_domain()),
        start_node('controller', scenario.path, rate_override, _bench_domain())],
        seconds, 'the controller process')
    bare_rate = float((bare.size - 1) / (bare[-1] - bare[0]))
    intervals = np.diff(arrivals)
    error = np.abs(intervals - 1.0 / rate) * 1e3
    achieved = float(intervals.size / intervals.sum())
    return {'control_rate': rate, 'achieved_rate': achieved, 'bare_timer_rate': bare_rate,
            'share_of_bare_timer': achieved / bare_rate,
            'period_error_ms_median': float(np.median(error)),
            'period_error_ms_p99': float(np.percentile(error, 99)),
            'period_error_ms_max': float(np.max(error)),
            'late_share': float(np.mean(intervals > 1.5 / rate)), 'commands': int(arrivals.size)}


def bench_wall(seconds: float) -> List[Dict[str, object]]:
    scenario = load_scenario(scenario_path(WALL_SCENARIO))
    return [wall_run(scenario, rate, seconds) for rate in (500.0, 1000.0)]


# recorder ----------------------------------------------------------------------------------
RECORDER_RATE = 1000.0      # Hz per topic: what a 1 kHz run offers on each of the seven topics
BURST = 5000                # messages per topic, as fast as this process publishes: a queue the
#                             recorder works through (within its depth: none dropped), a second
#                             or more of work, so that one lost time slice does not make the rate
BUSY = 'while True: pass'   # a busy process beside the recorder (the load of a simulation)
ONE_TAKE = 'floor, one take per wake-up'


def _recorded_messages() -> Dict[str, object]:
    """One message of each type the recorder records by default, by topic."""
    from .ros.interface import joint_state
    from .ros.recorder import RECORDED_TYPES
    samples = {name: msg_type() for name, msg_type in RECORDED_TYPES.items()}
    for name in ('joint_states', 'reference'):
        samples[name] = joint_state(samples[name].header.stamp, 0.1, 0.2, 0.3)
    return samples


def count_raw(out: Path, take_all: bool = True) -> int:
    """The floor: the recorder's subscriptions, taking as it does, that only count.

    Counts and the first and last receive time (ns) go to ``out`` every flush period (as the
    recorder flushes) and at the end (SIGINT). ``take_all`` False: one message per wake-up of
    the executor, as rclpy serves a subscription (and the recorder did before it took all).
    """
    from .ros.recorder import RECORD_DEPTH, RECORDED_TYPES, TAKE_AT_ONCE, RecorderOptions
    keep_discovery_local()
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)   # SIGINT: KeyboardInterrupt
    node = Node('bench_floor')
    seen = {'count': 0, 'first': 0, 'last': 0}

    def on_messages(subscription: Subscription, taken: int = 1,
                    most: int = TAKE_AT_ONCE if take_all else 1) -> None:
        """Count the message taken (1) and the ones queued behind it."""
        with subscription.handle:
            while taken < most and \
                    subscription.handle.take_message(subscription.msg_type, True) is not None:
                taken += 1
        if not taken:
            return
        now = time.time_ns()
        seen['count'] += taken
        seen['first'] = seen['first'] or now
        seen['last'] = now

    def save() -> None:
        if not out.exists() or json.loads(out.read_text()) != seen:
            out.write_text(json.dumps(seen))
    subscriptions: List[Subscription] = []
    for topic, msg_type in RECORDED_TYPES.items():
        subscriptions.append(node.create_subscription(
            msg_type, topic, lambda _, i=len(subscriptions): on_messages(subscriptions[i]),
            QoSProfile(depth=RECORD_DEPTH), raw=True))
    node.create_timer(RecorderOptions.flush_period, save)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for subscription in subscriptions:      # what is queued, as the recorder's drain
            on_messages(subscription, 0, RECORD_DEPTH)
        save()
        rclpy.try_shutdown()
    return 0


class _Offer:
    """Publishers of the recorder's seven topics in this process, the bench's own context."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=_bench_domain())
        self.node = Node('bench_offer', context=self.context)
        self.messages = _recorded_messages()
        self.publishers = [(self.node.create_publisher(type(msg), topic, STREAM_QOS), msg)
                           for topic, msg in self.messages.items()]

    def matched(self) -> bool:
        return all(pub.get_subscription_count() > 0 for pub, _ in self.publishers)

    def publish(self, per_topic: int, rate: float = 0.0) -> float:
        """``per_topic`` messages on every topic, at ``rate`` Hz per topic (0: at once).

        Returns the wall time (s) it took.
        """
        start = time.perf_counter()
        for k in range(per_topic):
            if rate > 0.0:
                delay = start + k / rate - time.perf_counter()
                if delay > 0.0:
                    time.sleep(delay)
            for pub, msg in self.publishers:
                pub.publish(msg)
        return time.perf_counter() - start

    def close(self) -> None:
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _settled(path: Path, quiet: float, timeout: float) -> None:
    """Wait until ``path`` has not changed for ``quiet`` s (the listener is through its queue)."""
    deadline, last, since = time.monotonic() + timeout, None, time.monotonic()
    while time.monotonic() < deadline:
        stat = path.stat() if path.exists() else None
        mark = (stat.st_size, stat.st_mtime_ns) if stat else None
        if mark != last:
            last, since = mark, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return
        time.sleep(0.05)


def recorder_run(kind: str, per_topic: int, rate: float, busy: int,
                 folder: Path) -> Dict[str, float]:
    """Offer ``per_topic`` messages on each of the seven topics to a listener process.

    ``kind`` 'recorder' is ``python -m pm_joint_ros.record``; 'floor' is :func:`count_raw`,
    'one take per wake-up' the same taking one message per wake-up.
    ``busy`` busy processes run beside it. Returns how many were offered and kept, the rate
    offered and the rate the listener took them in (messages over its first to last receive).
    """
    from rosbags.rosbag2 import Reader
    out = folder / f'{kind}-{time.time_ns()}'
    env = {**os.environ, 'ROS_DOMAIN_ID': str(_bench_domain())}
    if kind == 'recorder':
        args = [sys.executable, '-m', 'pm_joint_ros.record', '--ros-args', '-p',
                f'output:={out}']
        watched = out / f'{out.name}.mcap'
    else:
        args = [sys.executable, '-m', 'pm_joint_ros.bench', '--count-raw', str(out),
                *(['--one-take'] if kind == ONE_TAKE else [])]
        watched = out
    load = [subprocess.Popen([sys.executable, '-c', BUSY]) for _ in range(busy)]
    listener = subprocess.Popen(args, env=env, start_new_session=True,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    offer = _Offer()
    try:
        deadline = time.monotonic() + STARTUP
        while not offer.matched():
            if time.monotonic() > deadline or listener.poll() is not None:
                raise RuntimeError(f'the {kind} process did not subscribe')
            time.sleep(0.05)
        time.sleep(0.5)       # the listener's side of the match
        took = offer.publish(per_topic, rate)
        for pub, _ in offer.publishers:     # in the listener's queue: it can have them all
            pub.wait_for_all_acked(Duration(seconds=STARTUP))
        _settled(watched, quiet=1.0, timeout=STARTUP + 10 * took)
    finally:
        stop_children([listener])
        offer.close()
        for process in load:
            process.kill()
            process.wait()
    if kind == 'recorder':
        with Reader(out) as reader:
            times = sorted(t for _, t, _ in reader.messages())
        kept, first, last = len(times), times[0], times[-1]
    else:
        seen = json.loads(out.read_text())
        kept, first, last = seen['count'], seen['first'], seen['last']
    offered = per_topic * len(offer.publishers)
    return {'offered': offered, 'kept': kept, 'offered_per_s': offered / took,
            'taken_per_s': (kept - 1) / ((last - first) / 1e9) if last > first else 0.0}


RECORDER_CASES = ((f'queue of {BURST} per topic', BURST, 0.0, 0),
                  ('1 kHz per topic', None, RECORDER_RATE, 0),
                  ('1 kHz per topic, two busy processes beside', None, RECORDER_RATE, 2))


def bench_recorder(repeats: int, seconds: float) -> List[Dict[str, object]]:
    """The recorder against the floor, each case interleaved, repeat by repeat."""
    rows = []
    with tempfile.TemporaryDirectory(prefix='bench-recorder-') as folder:
        for label, per_topic, rate, busy in RECORDER_CASES:
            runs: Dict[str, List[Dict[str, float]]] = {'floor': [], ONE_TAKE: [],
                                                       'recorder': []}
            for _ in range(repeats):
                for kind in runs:
                    runs[kind].append(recorder_run(kind, per_topic or int(rate * seconds),
                                                   rate, busy, Path(folder)))
            for kind, results in runs.items():
                rows.append({'case': label, 'listener': kind,
                             'offered_per_s': spread([r['offered_per_s'] for r in results]),
                             'taken_per_s': spread([r['taken_per_s'] for r in results]),
                             'offered': results[0]['offered'],
                             'kept_min': min(r['kept'] for r in results),
                             'lossless_runs': sum(r['kept'] == r['offered'] for r in results)})
    return rows


# output ------------------------------------------------------------------------------------
def format_report(report: Dict[str, object]) -> str:
    """The tables of every section that ran, in Markdown."""
    lines = ['machine: ' + ', '.join(f'{k} {v}' for k, v in report['machine'].items()), '']
    if 'controller' in report:
        lines += ['| controller step | µs, median (min-max) |', '|---|---|']
        lines += [f"| {r['case']} | {spread_text(r['step_us'])} |" for r in report['controller']]
        lines.append('')
    if 'compensator' in report:
        c = report['compensator']
        lines += ['| NN2 compensator, per step | µs, median (min-max) | iterations |',
                  '|---|---|---|',
                  f"| static (the paper) | {spread_text(c['static_us'])} | 1 |",
                  f'| fixed point to {FIXED_POINT_TOLERANCE:g} V | '
                  f"{spread_text(c['fixed_point_us'])}"
                  f" | median {c['iterations_median']:g}, max {c['iterations_max']}, "
                  f"{c['not_converged']} of {c['steps']} not converged |", '']
    if 'offline' in report:
        lines += ['| offline simulation | simulated s per wall s |', '|---|---|']
        lines += [f"| {r['control_rate']:g} Hz | {spread_text(r['simulated_s_per_wall_s'])} |"
                  for r in report['offline']]
        lines.append('')
    if 'sweep' in report:
        lines += _sweep_lines(report['sweep'])
    if 'lockstep' in report:
        lines += ['| SIL lockstep, 1 kHz | real-time factor | µs per step | callbacks per step | '
                  'floor: bare round trip, µs | step / floor | controller | plant | '
                  'rest (executor, messages) |', '|---|---|---|---|---|---|---|---|---|']
        for r in report['lockstep']:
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
        lines.append('')
    if 'wall' in report:
        lines += [f'| wall clock, two processes, {WALL_SCENARIO} | achieved Hz | '
                  'floor: a bare rclpy timer, Hz | share of the floor | '
                  'period error ms: median / p99 / max | late > half a period |',
                  '|---|---|---|---|---|---|']
        lines += [f"| {r['control_rate']:g} Hz | {r['achieved_rate']:.0f} | "
                  f"{r['bare_timer_rate']:.0f} | {100 * r['share_of_bare_timer']:.1f} % | "
                  f"{r['period_error_ms_median']:.3f} / {r['period_error_ms_p99']:.2f} / "
                  f"{r['period_error_ms_max']:.1f} | {100 * r['late_share']:.1f} % |"
                  for r in report['wall']]
        lines.append('')
    if 'recorder' in report:
        lines += ['| recorder, seven topics | listener | offered msg/s | taken msg/s, median '
                  '(min-max) | kept, fewest | lossless runs |', '|---|---|---|---|---|---|']
        lines += [f"| {r['case']} | {r['listener']} | {r['offered_per_s']['median']:.0f} | "
                  f"{_whole(r['taken_per_s'])} | {r['kept_min']} of {r['offered']} | "
                  f"{r['lossless_runs']} of {r['taken_per_s']['repeats']} |"
                  for r in report['recorder']]
        lines.append('')
    return '\n'.join(lines)


def _sweep_lines(s: Dict[str, object]) -> List[str]:
    cores = s['cores']
    one = s['scalar_simulate']['median']
    rows = [('scalar simulate(), one run', s['scalar_simulate']),
            (f"sweep, this process, one by one ({s['runs'] // 8} runs)", s['sweep_local']),
            (f"sweep, this process, batched (B = {s['runs']})", s['sweep_local_batched']),
            (f"sweep, 1 Dask worker (B = {s['runs']})", s['sweep_workers_1']),
            (f"sweep, {cores} Dask workers (B = {s['runs'] // cores})",
             s[f'sweep_workers_{cores}'])]
    lines = [f"| {s['runs']} runs of {s['seconds_per_run']:g} s, {s['controller']} | "
             'run-steps per s | x scalar |', '|---|---|---|']
    lines += [f"| {label} | {spread_text(v)} | {v['median'] / one:.2f} |" for label, v in rows]
    lines += ['', '| parallel speed-up, 1 -> %d workers | x |' % cores, '|---|---|',
              f"| the sweep | {s['sweep_speedup']:.2f} |",
              f"| a pure-Python loop (the ceiling) | {s['spin_speedup']:.2f} |", '']
    lines += ['| one core, scalar and batched side by side | runs | run-steps per s, scalar | '
              'batched | x |', '|---|---|---|---|---|']
    lines += [f"| {b['scenario']}, {b['controller']} | {b['runs']} of {b['seconds_per_run']:g} s"
              f" | {spread_text(b['scalar'])} | {spread_text(b['batched'])} | {b['ratio']:.2f} |"
              for b in s['batched']]
    return lines + ['']


def run(sections: Sequence[str], quick: bool) -> Dict[str, object]:
    scenario = load_scenario(scenario_path(SCENARIO))
    repeats, seconds = (3, 2.0) if quick else (7, 10.0)
    report: Dict[str, object] = {'machine': machine(), 'scenario': SCENARIO, 'quick': quick}
    if 'controller' in sections:
        report['controller'] = bench_controller(scenario, repeats, int(seconds * 1000))
    if 'compensator' in sections:
        report['compensator'] = bench_compensator(scenario, repeats, seconds)
    if 'offline' in sections:
        report['offline'] = bench_offline(scenario, repeats, seconds / 2)
    if 'sweep' in sections:
        report['sweep'] = bench_sweep(scenario, min(repeats, 3), 16 if quick else 400,
                                      seconds / 5)
    if 'lockstep' in sections:
        measured = report['controller'][0]['step_us']['median'] if 'controller' in report \
            else None
        report['lockstep'] = bench_lockstep(scenario, min(repeats, 3), seconds / 2, measured)
    if 'wall' in sections:
        report['wall'] = bench_wall(seconds)
    if 'recorder' in sections:
        report['recorder'] = bench_recorder(min(repeats, 3), seconds / 2)
    return report


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='bench', description=__doc__.split('\n')[0])
    parser.add_argument('--quick', action='store_true',
                        help='3 repeats of 2 s instead of 7 of 10 s: a check, not a measurement')
    parser.add_argument('--out', type=Path, default=Path('results') / 'bench')
    parser.add_argument('--section', action='append', choices=SECTIONS,
                        help='run only this section (repeatable; default: all)')
    parser.add_argument('--count-raw', type=Path, help=argparse.SUPPRESS)   # the floor
    parser.add_argument('--one-take', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.count_raw:
        return count_raw(args.count_raw, take_all=not args.one_take)
    keep_discovery_local()
    report = run(args.section or SECTIONS, args.quick)
    print(format_report(report))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / 'bench.json'
    path.write_text(json.dumps(report, indent=2, default=_json_number) + '\n')
    print(f'wrote {path}')
    return 0


def _whole(s: Dict[str, float]) -> str:
    """A spread of large numbers (messages per second) as 'median (min-max)', whole."""
    return f"{s['median']:.0f} ({s['min']:.0f}-{s['max']:.0f})"


def _json_number(value):
    return float(value) if isinstance(value, (np.floating, np.integer)) else str(value)


if __name__ == '__main__':
    sys.exit(main())
