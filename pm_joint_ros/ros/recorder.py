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

"""Recorder node: the run's topics to a rosbag2 bag, as ``ros2 bag record`` would write it.

    record --ros-args --params-file config/case1_deadzone.yaml [-p output:=my_bag]
        [-p storage:=sqlite3] [-p "topics:=[joint_states, voltage_command]"]

Subscribes raw (the CDR bytes as they came over the wire, not re-serialized) and stamps each
message with its receive time on the node's clock (simulated time under ``use_sim_time``).
By default it records the topics of docs/design.md §7 and ``diagnostics`` (the nodes' counters of
refused input, timeouts and resets), all subscribed at once; any other name once it appears in the
graph. The bag is flushed every ``flush_period`` s of wall time, so a killed recorder loses at
most that much, and closed (summary and metadata.yaml) on Ctrl-C, SIGTERM or when the node is
destroyed, after what its subscriptions still hold has been taken and written (``drain``).

Losing nothing it could have had: each wake-up of a subscription takes every message queued on
it, not one (the executor's wait costs more than a take and a write), and each subscription
keeps RECORD_DEPTH messages, seconds of a 1 kHz run, for when the recorder gets no CPU for a
while (docs/design.md §7.8).
"""
from __future__ import annotations

from dataclasses import dataclass
import importlib
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple, Type

from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.subscription import Subscription

from ..core.parameter_fields import ParameterError, build, check_fields, parameter, specs_of
from ..core.parameters import CONTROLLER_PARAMETERS, PLANT_PARAMETERS
from .bag import STORAGES, BagError, BagWriter
from .interface import DIAGNOSTICS, QUIET_SUBSCRIPTION, STREAM_QOS, quiet_node_internals
from .node_main import run_node
from .parameters import declare
from .run_topics import RUN_TOPIC_TYPES, type_name

DISCOVERY_PERIOD = 0.5    # s between looks at the graph for topics of unknown type
# Messages each subscription holds until the recorder takes them: 10 s of one 1 kHz topic, as
# the stream publishers keep (rmw_fastrtps allocates the history as it fills).
RECORD_DEPTH = STREAM_QOS.depth
TAKE_AT_ONCE = 1000       # the most messages one wake-up takes from a subscription
# What is recorded by default: the run's topics and the nodes' diagnostics, types known.
RECORDED_TYPES: Dict[str, Type] = {**RUN_TOPIC_TYPES, DIAGNOSTICS: DiagnosticArray}


def default_output() -> str:
    """The folder name ``ros2 bag record`` chooses: rosbag2_YYYY_MM_DD-HH_MM_SS."""
    return time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S')


def _message_class(name: str) -> Type:
    """The Python class of a type name such as ``std_msgs/msg/Float64``."""
    package, kind, message = name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), message)


@dataclass(frozen=True)
class RecorderOptions:
    """What the recorder records, where, and how often it flushes (all fixed once started)."""

    topics: List[str] = parameter(list(RECORDED_TYPES), 'Topics to record (relative names follow '
                                  'the namespace)')
    storage: str = parameter('mcap', 'rosbag2 storage', choices=tuple(STORAGES))
    output: str = parameter('', 'Bag folder to create (must not exist); empty: '
                            'rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory')
    flush_period: float = parameter(0.2, 'Wall time between flushes to disk: the most a killed '
                                    'recorder can lose', unit='s', low=0.01, high=60.0)

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.topics:
            raise ParameterError("parameter 'topics' is empty: nothing to record")


RECORDER_PARAMETERS = specs_of(RecorderOptions)


class RecorderNode(Node):
    """Records the chosen topics into one bag; see the module docstring."""

    def __init__(self, tap: Optional[Callable[[str, bytes], None]] = None, **kwargs) -> None:
        """``tap``: called with (topic, raw message) after each message is written."""
        super().__init__('recorder', **kwargs)
        self.tap = tap
        shared = [s.name for s in PLANT_PARAMETERS + CONTROLLER_PARAMETERS]
        options = build(RecorderOptions, declare(self, RECORDER_PARAMETERS, shared))
        topics = options.topics
        try:
            self.bag = BagWriter(Path(options.output or default_output()), options.storage)
        except BagError as err:
            raise ParameterError(f"parameter 'output': {err}") from None
        self.types: Dict[str, str] = {}          # absolute topic name -> type name
        self.recorded: List[Tuple[str, Subscription]] = []
        self.pending: List[str] = []             # names whose type the graph has not shown yet
        for topic in topics:
            if topic in RECORDED_TYPES:
                # the run's own topics: offered as recorded, so no QoS events to watch for
                self._subscribe(self.resolve_topic_name(topic), RECORDED_TYPES[topic],
                                QoSProfile(depth=RECORD_DEPTH,
                                           reliability=STREAM_QOS.reliability),
                                QUIET_SUBSCRIPTION)
            else:
                self.pending.append(self.resolve_topic_name(topic))
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(options.flush_period, self.bag.flush, clock=steady)
        if self.pending:
            self.discovery = self.create_timer(DISCOVERY_PERIOD, self.discover, clock=steady)
        quiet_node_internals(self)
        self.get_logger().info(f'recording {len(topics)} topics to {self.bag.path} '
                               f'({options.storage})')

    def _subscribe(self, topic: str, msg_type: Type, qos: QoSProfile,
                   event_callbacks: Optional[SubscriptionEventCallbacks] = None) -> None:
        self.types[topic] = type_name(msg_type)
        subscription = self.create_subscription(
            msg_type, topic, lambda data: self.on_messages(topic, subscription, data), qos,
            raw=True, event_callbacks=event_callbacks)
        self.recorded.append((topic, subscription))

    def discover(self) -> None:
        """Subscribe each pending topic once a publisher shows its type, with adapted QoS."""
        graph = dict(self.get_topic_names_and_types())
        for topic in [t for t in self.pending if t in graph]:
            self.pending.remove(topic)
            offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)]
            qos = QoSProfile(depth=RECORD_DEPTH)
            if any(p.reliability != ReliabilityPolicy.RELIABLE for p in offered):
                qos.reliability = ReliabilityPolicy.BEST_EFFORT
            if offered and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered):
                qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
            self._subscribe(topic, _message_class(graph[topic][0]), qos)
            self.get_logger().info(f'recording {topic} ({graph[topic][0]})')
        if not self.pending:
            self.discovery.cancel()

    def on_message(self, topic: str, data: bytes) -> None:
        """Write one raw message at its receive time; a topic's first message registers it."""
        stamp = self.get_clock().now().nanoseconds
        if topic not in self.bag.connections:
            offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)]
            self.bag.add_topic(topic, self.types[topic], offered)
        self.bag.write(topic, stamp, data)
        if self.tap is not None:
            self.tap(topic, data)

    def on_messages(self, topic: str, subscription: Subscription, data: bytes) -> None:
        """Write the message the executor took, then the ones queued behind it (up to a bound)."""
        self.on_message(topic, data)
        self.take_queued(topic, subscription, TAKE_AT_ONCE - 1)

    def take_queued(self, topic: str, subscription: Subscription, most: int) -> int:
        """Take and write up to ``most`` messages queued on ``subscription``; how many."""
        taken = 0
        with subscription.handle:     # as the executor takes: rcl_take, raw CDR bytes
            while taken < most:
                message = subscription.handle.take_message(subscription.msg_type, True)
                if message is None:
                    break
                self.on_message(topic, message[0])
                taken += 1
        return taken

    def drain(self) -> None:
        """Take what the subscriptions hold when the recorder stops (before the bag is closed)."""
        for topic, subscription in self.recorded:
            self.take_queued(topic, subscription, RECORD_DEPTH)

    def destroy_node(self) -> None:
        """Close the bag, then the node."""
        self.bag.close()
        counts = self.bag.counts()
        # If the context is gone (shut down by its owner): log to the console only, through a
        # logger that rcl does not route to the node's /rosout publisher.
        logger = (self.get_logger() if self.context.ok()
                  else rclpy.logging.get_logger(f'{self.get_logger().name}.bag'))
        logger.info(f'wrote {self.bag.path}: {sum(counts.values())} messages on '
                    f'{len(counts)} topics')
        super().destroy_node()


def main(args=None) -> int:
    return run_node('record', RecorderNode, specs_of(RecorderOptions), args)


if __name__ == '__main__':
    sys.exit(main())
