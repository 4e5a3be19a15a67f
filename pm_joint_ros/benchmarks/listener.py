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


"""A node in the bench's process that notes when each message of one topic arrives."""
from __future__ import annotations

import time
from typing import Callable, List

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from ..ros.spinning import shut_down, spin_until
from .harness import bench_domain


class Listener:
    """One subscription on a context and executor of its own; arrival times by perf_counter."""

    def __init__(self, msg_type, topic: str, qos) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=bench_domain())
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
        return spin_until(self.executor, condition, timeout)

    def close(self) -> None:
        shut_down(self.executor, [self.node], self.context)
