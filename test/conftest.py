"""Shared helpers of the test suite."""
import contextlib
import itertools
import os
import time
from pathlib import Path
from typing import Callable, Iterator, Optional

import numpy as np
import pytest
import rclpy
from rclpy.context import Context

from pm_joint_ros.core.scenarios import Scenario, load_scenario
from pm_joint_ros.study import run

CONFIG = Path(__file__).resolve().parent.parent / 'config'


@pytest.fixture(scope='session')
def scenarios() -> dict:
    """Every scenario file of config/, loaded once, by stem."""
    return {path.stem: load_scenario(path) for path in sorted(CONFIG.glob('*.yaml'))}


def scenario(name: str) -> Scenario:
    return load_scenario(CONFIG / f'{name}.yaml')


def run_cache(scenarios: dict, duration: float) -> Callable:
    """``get(name, controller='adaptive_nn:default', rate=None)``: an offline run of
    ``duration`` s, each computed once."""
    cache = {}

    def get(name: str, controller: str = 'adaptive_nn:default', rate: Optional[float] = None):
        key = (name, controller, rate)
        if key not in cache:
            cache[key] = run(scenarios[name], controller, duration, rate)
        return cache[key]
    return get


def rms_between(trace: dict, start: float, end: float) -> float:
    """RMS of e1 over start <= t < end of a run's trace."""
    t, e1 = trace['t'], trace['e1']
    window = (t >= start) & (t < end)
    return float(np.sqrt(np.mean(e1[window] ** 2)))


# ROS tests: every test its own domain and context, discovery on this host only
# (docs/design.md §8).
# PM_TEST_DOMAINS=FIRST:COUNT chooses the domain ids, so that suites run side by side on one
# host stay apart.
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
_FIRST, _COUNT = (int(x) for x in os.environ.get('PM_TEST_DOMAINS', '10:90').split(':'))
_domains = itertools.count()


def new_domain_id() -> int:
    return _FIRST + next(_domains) % _COUNT


@pytest.fixture
def domain_id() -> int:
    """A ROS domain of this test's own."""
    return new_domain_id()


@contextlib.contextmanager
def ros_context(domain: int, params_file: Optional[Path] = None) -> Iterator[Context]:
    """An initialized rclpy Context, shut down on the way out whatever happens."""
    context = Context()
    args = ['--ros-args', '--params-file', str(params_file)] if params_file else None
    rclpy.init(args=args, context=context, domain_id=domain)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


def spin_until(executor, condition: Callable[[], bool], timeout: float = 30.0) -> bool:
    """Spin until ``condition()`` holds; False after ``timeout`` s (a hang guard, not a timing)."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.05)
    return True
