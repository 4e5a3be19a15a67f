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

The SIL monitor feeds this collector the serialized messages of its subscriptions (or of the
recorder's), the bag reader those of the bag, so metrics computed from a recording are the same
code as the live ones.
"""
from __future__ import annotations

from collections import Counter
from functools import partial
from typing import Callable, Dict, Iterator, Mapping, Optional, Type

from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

from ..core.run_samples import RunSamples
from .interface import (ACTUATOR_OUTPUT, CLOCK, CONTROLLER_STATE, JOINT_STATES, REFERENCE,
                        TRUE_JOINT_STATES, VOLTAGE_COMMAND, nanoseconds_of, read_joint)

# Every topic of docs/design.md §7 with its message type: what the recorder records by default.
RUN_TOPIC_TYPES: Dict[str, Type] = {
    JOINT_STATES: JointState, TRUE_JOINT_STATES: JointState, VOLTAGE_COMMAND: Float64,
    ACTUATOR_OUTPUT: Float64,
    REFERENCE: JointState, CONTROLLER_STATE: Float64MultiArray, CLOCK: Clock,
}


def type_name(msg_type: Type) -> str:
    """ROS 2 name of a message class, e.g. ``sensor_msgs/msg/JointState``."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


class LabelledValues(Mapping[str, float]):
    """A serialized controller_state's labelled values, decoded when first read.

    A run keeps only its latest controller_state, and decoding one (eleven labels) costs as
    much as a step of the controller's law (docs/benchmarks.md): every one but the last would
    be thrown away.
    """

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.values: Optional[Dict[str, float]] = None

    def _decoded(self) -> Dict[str, float]:
        if self.values is None:
            msg = deserialize_message(self.data, Float64MultiArray)
            self.values = {d.label: v for d, v in zip(msg.layout.dim, msg.data)}
        return self.values

    def __getitem__(self, label: str) -> float:
        return self._decoded()[label]

    def __iter__(self) -> Iterator[str]:
        return iter(self._decoded())

    def __len__(self) -> int:
        return len(self._decoded())


def _decode(msg_type: Type, callback: Callable, data: bytes) -> None:
    callback(deserialize_message(data, msg_type))


class RunCollector:
    """Keeps the messages of one run as RunSamples, and how many came per topic."""

    def __init__(self, lockstep: bool = False) -> None:
        self.samples = RunSamples(lockstep=lockstep)
        self.counts: Counter = Counter()
        self.truth = False     # true_joint_states seen: the metrics use it, not joint_states

    def raw_handlers(self) -> Dict[str, Callable[[bytes], None]]:
        """Topic (relative name) -> callback of a serialized message, for every topic used.

        Each is decoded as it comes, but controller_state, of which only the latest is kept.
        """
        decoded = {JOINT_STATES: self.on_state, TRUE_JOINT_STATES: self.on_true_state,
                   REFERENCE: self.on_reference, VOLTAGE_COMMAND: self.on_command,
                   ACTUATOR_OUTPUT: self.on_output}
        handlers: Dict[str, Callable[[bytes], None]] = {
            topic: partial(_decode, RUN_TOPIC_TYPES[topic], callback)
            for topic, callback in decoded.items()}
        handlers[CONTROLLER_STATE] = self.on_controller_state
        return handlers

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
            self.samples.states[nanoseconds_of(msg.header.stamp)] = joint[:2]

    def on_reference(self, msg: JointState) -> None:
        self.counts[REFERENCE] += 1
        self.samples.references.append((nanoseconds_of(msg.header.stamp),
                                        msg.position[0], msg.velocity[0]))

    def on_command(self, msg: Float64) -> None:
        self.counts[VOLTAGE_COMMAND] += 1
        self.samples.commands.append(msg.data)

    def on_output(self, msg: Float64) -> None:
        self.counts[ACTUATOR_OUTPUT] += 1
        self.samples.outputs.append(msg.data)

    def on_controller_state(self, data: bytes) -> None:
        self.counts[CONTROLLER_STATE] += 1
        self.samples.controller_state = LabelledValues(data)
