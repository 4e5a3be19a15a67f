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

"""The monitor of a run: a node that listens to every topic of the run and keeps it as samples."""
from __future__ import annotations

from rclpy.node import Node

from .interface import (QUIET_SUBSCRIPTION, REFERENCE, STREAM_QOS, UNSERVED_NODE,
                        UNSERVED_OVERRIDES, VOLTAGE_COMMAND, quiet_node_internals)
from .run_topics import RUN_TOPIC_TYPES, RunCollector


class SilMonitor(Node):
    """Listens to every topic of the run and keeps it as RunSamples, with counts per topic.

    ``lockstep``: a run in simulated time, where an instant is complete with its output.
    ``subscribe`` False: no subscriptions of its own; it is fed the raw messages a recorder takes
    (``on_raw``), so that a recorded run is listened to once, and the metrics are computed from
    exactly the messages in the bag.
    """

    def __init__(self, lockstep: bool = False, subscribe: bool = True, **kwargs) -> None:
        super().__init__('sil_monitor', **UNSERVED_NODE,
                         parameter_overrides=UNSERVED_OVERRIDES, **kwargs)
        self.collector = RunCollector(lockstep)
        self.samples = self.collector.samples
        handlers = self.collector.raw_handlers()
        self.raw_handlers = {self.resolve_topic_name(topic): handler
                             for topic, handler in handlers.items()}
        # raw, as the recorder's: each message is decoded by the collector, and only if used
        for topic, handler in handlers.items() if subscribe else ():
            self.create_subscription(RUN_TOPIC_TYPES[topic], topic, handler, STREAM_QOS, raw=True,
                                     event_callbacks=QUIET_SUBSCRIPTION)
        quiet_node_internals(self)

    def on_raw(self, topic: str, data: bytes) -> None:
        """One serialized message of ``topic`` (absolute name), as a recorder took it."""
        handler = self.raw_handlers.get(topic)
        if handler is not None:
            handler(data)

    def controller_is_up(self) -> bool:
        return self.count_publishers(REFERENCE) > 0 and self.count_publishers(VOLTAGE_COMMAND) > 0
