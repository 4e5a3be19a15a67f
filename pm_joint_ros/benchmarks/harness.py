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


"""What every benchmark shares: a run's length, repeats and their spread, the machine.

Every figure is the median over repeats, with the smallest and largest repeat as its spread.
"""
from __future__ import annotations

import dataclasses
import importlib.metadata
import os
import platform
import time
from pathlib import Path
from typing import Callable, Dict, Mapping, Sequence

import numpy as np

from ..core.network import sigmoid
from ..core.operations import ONE_RUN
from ..core.scenarios import Scenario

STARTUP = 60.0   # s of wall time for child processes to come up and connect


@dataclasses.dataclass(frozen=True)
class BenchRun:
    """One ``bench`` run: its scenario, full length or ``--quick``, and its report so far.

    A later section may reuse the rows of one that ran before it (lockstep the controller's).
    """

    scenario: Scenario
    quick: bool
    report: Mapping[str, object]

    @property
    def repeats(self) -> int:
        return 3 if self.quick else 7

    @property
    def slow_repeats(self) -> int:
        """Repeats of the slow sections (the sweep and the ROS ones): at most 3."""
        return min(self.repeats, 3)

    @property
    def seconds(self) -> float:
        return 2.0 if self.quick else 10.0


def spread(values: Sequence[float]) -> Dict[str, float]:
    """Median of the repeats and their range."""
    return {'median': float(np.median(values)), 'min': float(np.min(values)),
            'max': float(np.max(values)), 'repeats': len(values)}


def repeat(measure: Callable[[], float], repeats: int) -> Dict[str, float]:
    """The spread of ``repeats`` calls of ``measure``."""
    return spread([measure() for _ in range(repeats)])


def timed(work: Callable[[], object]) -> float:
    """The wall time (s) of one call of ``work``."""
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def busy_loop(iterations: int) -> int:
    """A pure-Python loop: its parallel speed-up is the machine's ceiling (the sweep section)."""
    total = 0
    for i in range(iterations):
        total += i
    return total


def law_floor_us(repeats: int, steps: int) -> float:
    """The floor of one run's control step, us: the paper's law's NN products alone.

    NN1 (3 x 11) and NN2 (5 x 21) as the law makes them (``ONE_RUN``'s vector-matrix products
    into buffers, the sigmoids, the two output dot products), without the rest of the step.
    """
    w_a, w_b = np.full((3, 11), 0.1), np.full((5, 21), 0.1)
    y_a, y_b = np.ones(3), np.ones(5)
    psi_a, psi_b, z_a, z_b = np.ones(12), np.ones(22), np.zeros(11), np.zeros(21)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            psi_a[:-1] = sigmoid(ONE_RUN.vector_matrix(y_a, w_a, out=z_a), out=z_a)
            ONE_RUN.dot(psi_a, psi_a)
            sigmoid(ONE_RUN.vector_matrix(y_b, w_b, out=z_b), out=psi_b[:-1])
            ONE_RUN.dot(psi_b, psi_b)
        times.append((time.perf_counter() - start) / steps * 1e6)
    return float(np.median(times))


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


def json_number(value: object) -> object:
    """numpy numbers as JSON numbers, anything else JSON cannot hold as its text."""
    return float(value) if isinstance(value, (np.floating, np.integer)) else str(value)


def bench_domain() -> int:
    """The ROS domain of the benchmarks' nodes and child processes."""
    return int(os.environ.get('ROS_DOMAIN_ID', '42'))
