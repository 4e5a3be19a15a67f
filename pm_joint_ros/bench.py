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
* ``controller``: one control step (``AdaptiveController.step``), paper sizes and larger, and pd.
* ``compensator``: the paper's static NN2 against the same network solved, as a recurrent
  compensator must, for its fixed point ``u_dl = NN(u_dc - u_dl + u_dr, ...)`` at every step.
* ``offline``: simulated seconds per wall second of the offline simulation at 1 and 10 kHz.
* ``sweep``: run-steps per second of today's scalar ``simulate()`` (a study run) and of a sweep
  of random dead-zones in this process, on one Dask worker and on a worker per core, with the
  parallel speed-up of a pure-Python loop on the same workers beside it (the machine's ceiling).
* ``lockstep``: SIL real-time factor in simulated-time lockstep at 1 kHz, one process on a
  SingleThreadedExecutor, on the EventsExecutor, and two processes; the time of one control
  step split into controller, plant and the rest (executor, serialization, DDS).
* ``wall``: wall-clock mode at 500 Hz and 1 kHz, two processes, the physical joint: the
  commands' arrival rate and period error as seen by a listener.
"""
from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from .core.control_law import AdaptiveController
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

SCENARIO = 'case1_deadzone'
WALL_SCENARIO = 'physical'      # at rest on 0 V: late periods cannot make it run away
SECTIONS = ('controller', 'compensator', 'offline', 'sweep', 'lockstep', 'wall')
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

        def measure(controller: AdaptiveController = controller) -> float:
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


def bench_uncertainty_set(scenario: Scenario, runs: int, seconds: float) -> UncertaintySet:
    """The study's random dead-zones on ``scenario``, ``runs`` of ``seconds``, as a sweep."""
    ranges = (('deadzone_lower', (-5.0, -1.0)), ('deadzone_upper', (1.0, 6.0)),
              ('slope_lower', (0.5, 1.5)), ('slope_upper', (0.5, 1.5)))
    return UncertaintySet(Path('bench'), scenario, SWEEP_CONTROLLER, runs, 1, seconds, {},
                          tuple(Distribution(n, 'uniform', r) for n, r in ranges))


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
    return report


# SIL ---------------------------------------------------------------------------------------
def lockstep_in_process(scenario: Scenario, seconds: float, executor_kind: str) -> float:
    """Real-time factor of plant and controller in this process, lockstep, no monitor.

    The nodes spin on ``EXECUTORS[executor_kind]`` of the entry script.
    """
    context = Context()
    rclpy.init(args=['--ros-args', '--params-file', str(scenario.path)], context=context,
               domain_id=_bench_domain())
    overrides = node_overrides('sim', 0.0, subscribers=1)
    executor = EXECUTORS[executor_kind](context=context)
    controller = ControllerNode(context=context, parameter_overrides=overrides['controller'])
    plant = PlantNode(context=context, parameter_overrides=overrides['plant'])
    try:
        executor.add_node(controller)
        executor.add_node(plant)
        while not plant.started:
            executor.spin_once(timeout_sec=0.01)
        start, end_ns = time.perf_counter(), int(seconds * 1e9)
        # spin_once: EventsExecutor.spin() is unsafe (docs/design.md §8)
        while plant.t_ns < end_ns:
            executor.spin_once(timeout_sec=0.1)
        return seconds / (time.perf_counter() - start)
    finally:
        executor.shutdown()
        plant.destroy_node()
        controller.destroy_node()
        rclpy.try_shutdown(context=context)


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
    cases = (('one process, SingleThreadedExecutor',
              lambda: lockstep_in_process(scenario, seconds, 'single')),
             ('one process, EventsExecutor (spin_once)',
              lambda: lockstep_in_process(scenario, seconds, 'events')),
             ('two processes', lambda: lockstep_two_processes(scenario, seconds)))
    for label, measure in cases:
        try:
            rtf = repeat(measure, repeats)
        except Exception as err:          # an executor that fails is a result, not a crash
            rows.append({'case': label, 'error': f'{type(err).__name__}: {err}'})
            continue
        step_us = 1e6 / (rtf['median'] * scenario.control_rate)
        rows.append({'case': label, 'real_time_factor': rtf, 'step_us': step_us,
                     'controller_us': controller_us, 'plant_us': plant_us,
                     'rest_us': step_us - controller_us - plant_us})
    return rows


def wall_run(scenario: Scenario, rate: float, seconds: float) -> Dict[str, float]:
    """Two processes in wall-clock time; command arrival times at a listener in this one."""
    rate_override = [Parameter('control_rate', value=rate)]
    listener = _Listener(Float64, VOLTAGE_COMMAND, STREAM_QOS)
    children = []
    try:
        children += [start_node('plant', scenario.path, rate_override, _bench_domain()),
                     start_node('controller', scenario.path, rate_override, _bench_domain())]
        if not listener.spin_until(lambda: len(listener.arrivals) > 0, STARTUP):
            raise RuntimeError('the controller process published no voltage_command')
        first = listener.arrivals[-1]
        listener.spin_until(lambda: listener.arrivals[-1] - first >= seconds, seconds + STARTUP)
    finally:
        stop_children(children)
        listener.close()
    arrivals = np.array([t for t in listener.arrivals if t >= first])
    intervals = np.diff(arrivals)
    error = np.abs(intervals - 1.0 / rate) * 1e3
    return {'control_rate': rate, 'achieved_rate': float(intervals.size / intervals.sum()),
            'period_error_ms_median': float(np.median(error)),
            'period_error_ms_p99': float(np.percentile(error, 99)),
            'period_error_ms_max': float(np.max(error)),
            'late_share': float(np.mean(intervals > 1.5 / rate)), 'commands': int(arrivals.size)}


def bench_wall(seconds: float) -> List[Dict[str, object]]:
    scenario = load_scenario(scenario_path(WALL_SCENARIO))
    return [wall_run(scenario, rate, seconds) for rate in (500.0, 1000.0)]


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
        lines += ['| SIL lockstep, 1 kHz | real-time factor | µs per step | controller | plant |'
                  ' rest (executor, messages) |', '|---|---|---|---|---|---|']
        for r in report['lockstep']:
            if 'error' in r:
                lines.append(f"| {r['case']} | {r['error']} | | | | |")
            else:
                lines.append(f"| {r['case']} | {spread_text(r['real_time_factor'])} | "
                             f"{r['step_us']:.0f} | {r['controller_us']:.1f} | "
                             f"{r['plant_us']:.1f} | {r['rest_us']:.0f} |")
        lines.append('')
    if 'wall' in report:
        lines += [f'| wall clock, two processes, {WALL_SCENARIO} | achieved Hz | '
                  'period error ms: median / p99 / max | late > half a period |',
                  '|---|---|---|---|']
        lines += [f"| {r['control_rate']:g} Hz | {r['achieved_rate']:.0f} | "
                  f"{r['period_error_ms_median']:.3f} / {r['period_error_ms_p99']:.2f} / "
                  f"{r['period_error_ms_max']:.1f} | {100 * r['late_share']:.1f} % |"
                  for r in report['wall']]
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
    return lines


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
    return report


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='bench', description=__doc__.split('\n')[0])
    parser.add_argument('--quick', action='store_true',
                        help='3 repeats of 2 s instead of 7 of 10 s: a check, not a measurement')
    parser.add_argument('--out', type=Path, default=Path('results') / 'bench')
    parser.add_argument('--section', action='append', choices=SECTIONS,
                        help='run only this section (repeatable; default: all)')
    args = parser.parse_args(argv)
    keep_discovery_local()
    report = run(args.section or SECTIONS, args.quick)
    print(format_report(report))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / 'bench.json'
    path.write_text(json.dumps(report, indent=2, default=_json_number) + '\n')
    print(f'wrote {path}')
    return 0


def _json_number(value):
    return float(value) if isinstance(value, (np.floating, np.integer)) else str(value)


if __name__ == '__main__':
    sys.exit(main())
