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


"""The wall section: wall-clock mode at 500 Hz and 1 kHz, two processes, the physical joint.

The commands' arrival rate and period error as seen by a listener, beside the floor: a bare
rclpy timer publishing at the rate in its own process.
"""
from __future__ import annotations

import os
import subprocess
import sys
from typing import Callable, Dict, List

import numpy as np
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from ..core.scenarios import load_scenario, Scenario, scenario_path
from ..ros.interface import keep_discovery_local, STREAM_QOS, VOLTAGE_COMMAND
from ..ros.processes import start_node, stop_children
from .harness import bench_domain, BenchRun, STARTUP
from .listener import Listener

SCENARIO = 'physical'      # at rest on 0 V: late periods cannot make it run away
CONTROL_RATES = (500.0, 1000.0)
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
    listener = Listener(Float64, topic, STREAM_QOS)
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
    env = {**os.environ, 'ROS_DOMAIN_ID': str(bench_domain())}
    bare = _arrivals('bench_bare_timer', lambda: [subprocess.Popen(
        [sys.executable, '-c', BARE_TIMER, str(rate)], env=env, start_new_session=True)],
        seconds, 'the bare timer')
    arrivals = _arrivals(VOLTAGE_COMMAND, lambda: [
        start_node('plant', scenario.path, rate_override, bench_domain()),
        start_node('controller', scenario.path, rate_override, bench_domain())],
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


def measure(run: BenchRun) -> List[Dict[str, float]]:
    keep_discovery_local()
    scenario = load_scenario(scenario_path(SCENARIO))
    return [wall_run(scenario, rate, run.seconds) for rate in CONTROL_RATES]


def table(rows: List[Dict[str, float]]) -> List[str]:
    return [f'| wall clock, two processes, {SCENARIO} | achieved Hz | '
            'floor: a bare rclpy timer, Hz | share of the floor | '
            'period error ms: median / p99 / max | late > half a period |',
            '|---|---|---|---|---|---|',
            *(f"| {r['control_rate']:g} Hz | {r['achieved_rate']:.0f} | "
              f"{r['bare_timer_rate']:.0f} | {100 * r['share_of_bare_timer']:.1f} % | "
              f"{r['period_error_ms_median']:.3f} / {r['period_error_ms_p99']:.2f} / "
              f"{r['period_error_ms_max']:.1f} | {100 * r['late_share']:.1f} % |"
              for r in rows), '']
