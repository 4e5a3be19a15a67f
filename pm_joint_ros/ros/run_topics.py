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

"""The run's topics (docs/design.md §7) to RunSamples: one code path, live and from a bag.

The SIL monitor feeds this collector from its subscriptions, the bag reader from the messages
it deserializes, so metrics computed from a recording are the same code as the live ones.
"""
from __future__ import annotations

from collections import Counter
from typing import Callable, Dict, Tuple, Type

from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

from ..core.run_samples import RunSamples
from .interface import (ACTUATOR_OUTPUT, CLOCK, CONTROLLER_STATE, JOINT_STATES, REFERENCE,
                        TRUE_JOINT_STATES, VOLTAGE_COMMAND, read_joint)

# Every topic of docs/design.md §7 with its message type: what the recorder records by default.
RUN_TOPIC_TYPES: Dict[str, Type] = {
    JOINT_STATES: JointState, TRUE_JOINT_STATES: JointState, VOLTAGE_COMMAND: Float64,
    ACTUATOR_OUTPUT: Float64,
    REFERENCE: JointState, CONTROLLER_STATE: Float64MultiArray, CLOCK: Clock,
}


def type_name(msg_type: Type) -> str:
    """ROS 2 name of a message class, e.g. ``sensor_msgs/msg/JointState``."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


class RunCollector:
    """Keeps the messages of one run as RunSamples, and how many came per topic."""

    def __init__(self, lockstep: bool = False) -> None:
        self.samples = RunSamples(lockstep=lockstep)
        self.counts: Counter = Counter()
        self.truth = False     # true_joint_states seen: the metrics use it, not joint_states

    def handlers(self) -> Dict[str, Tuple[Type, Callable]]:
        """Topic (relative name) -> (message type, callback) of every topic the metrics need."""
        return {JOINT_STATES: (JointState, self.on_state),
                TRUE_JOINT_STATES: (JointState, self.on_true_state),
                REFERENCE: (JointState, self.on_reference),
                VOLTAGE_COMMAND: (Float64, self.on_command),
                ACTUATOR_OUTPUT: (Float64, self.on_output),
                CONTROLLER_STATE: (Float64MultiArray, self.on_controller_state)}

    def on_state(self, msg: JointState) -> None:
        self.counts[JOINT_STATES] += 1
        if not self.truth:
            self._keep_state(msg)

    def on_true_state(self, msg: JointState) -> None:
        """The true state of a joint whose sensor is not exact: the one the metrics use."""
        self.counts[TRUE_JOINT_STATES] += 1
        if not self.truth:
            self.truth = True
            self.samples.states.clear()      # measurements kept before the first true state
        self._keep_state(msg)

    def _keep_state(self, msg: JointState) -> None:
        joint, _ = read_joint(msg)
        if joint is not None:
            self.samples.states[Time.from_msg(msg.header.stamp).nanoseconds] = joint[:2]

    def on_reference(self, msg: JointState) -> None:
        self.counts[REFERENCE] += 1
        self.samples.references.append((Time.from_msg(msg.header.stamp).nanoseconds,
                                        msg.position[0], msg.velocity[0]))

    def on_command(self, msg: Float64) -> None:
        self.counts[VOLTAGE_COMMAND] += 1
        self.samples.commands.append(msg.data)

    def on_output(self, msg: Float64) -> None:
        self.counts[ACTUATOR_OUTPUT] += 1
        self.samples.outputs.append(msg.data)

    def on_controller_state(self, msg: Float64MultiArray) -> None:
        self.counts[CONTROLLER_STATE] += 1
        self.samples.controller_state = {d.label: v for d, v in zip(msg.layout.dim, msg.data)}
