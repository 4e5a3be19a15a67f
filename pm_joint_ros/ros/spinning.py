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

"""Spinning nodes in this process: until something holds, with a deadline, and the end of it.

What ``sil``, the benchmarks and the tests share: a wait for nodes to find each other or for a
run to get somewhere, bounded by a hang guard (wall time, not a timing), and the order in which
an in-process run is taken down.
"""
from __future__ import annotations

import time
from typing import Callable, Iterable, Optional

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.node import Node

SPIN_WAIT = 0.05     # s: the longest one spin waits for work, so how late a condition is seen


def wait_until(condition: Callable[[], bool], timeout: float,
               step: Callable[[], object]) -> bool:
    """Call ``step`` until ``condition()`` holds; False once ``timeout`` s of wall time passed."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        step()
    return True


def spin_until(executor: Executor, condition: Callable[[], bool],
               timeout: float = 30.0) -> bool:
    """Spin ``executor`` until ``condition()`` holds; False after ``timeout`` s (a hang guard)."""
    return wait_until(condition, timeout, lambda: executor.spin_once(timeout_sec=SPIN_WAIT))


def shut_down(executor: Executor, nodes: Iterable[Node],
              context: Optional[Context] = None) -> None:
    """Shut ``executor`` down, destroy ``nodes``, then shut ``context`` down if given.

    In that order: no node is destroyed while the executor may still run one of its callbacks,
    and a recorder, which closes its bag as it is destroyed, still has its context.
    """
    executor.shutdown()
    for node in nodes:
        node.destroy_node()
    if context is not None:
        rclpy.try_shutdown(context=context)
