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

"""rosbag2 bags of a run: written from raw CDR bytes with ``rosbags``, read back into RunSamples.

Writing: metadata version 9, MCAP (default) or sqlite3 storage, each topic with the QoS its
publishers offered, as ``ros2 bag record`` writes it. ``rosbags`` keeps an MCAP chunk in memory
until it reaches 1 MiB and commits sqlite3 only on close, so a killed process would lose the
whole run; ``BagWriter.flush`` closes the chunk and flushes the file (MCAP) or commits (sqlite3),
and the recorder calls it periodically, which bounds what a crash can lose to one flush period.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Sequence, Tuple

from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from rosbags.interfaces import (Connection, Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.errors import ReaderError, WriterError
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.typesys import Stores, get_typestore

from .interface import CLOCK
from .run_topics import RunCollector

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
# What the figures and the metrics need; controller_state only adds the final adaptive state.
NEEDED_TOPICS = ('joint_states', 'reference', 'voltage_command', 'actuator_output')


class BagError(Exception):
    """A bag that cannot be written or read as a run, in one line."""


def bag_qos(profile: QoSProfile) -> Qos:
    """An rclpy QoS profile as rosbags writes it into offered_qos_profiles (same enum values)."""
    def time(d: Duration) -> QosTime:
        return QosTime(d.nanoseconds // 10**9, d.nanoseconds % 10**9)
    return Qos(QosHistory(int(profile.history)), profile.depth,
               QosReliability(int(profile.reliability)), QosDurability(int(profile.durability)),
               time(profile.deadline), time(profile.lifespan),
               QosLiveliness(int(profile.liveliness)), time(profile.liveliness_lease_duration),
               bool(profile.avoid_ros_namespace_conventions))


class BagWriter:
    """One rosbag2 bag being written; topics are added as their first message arrives."""

    def __init__(self, path: Path, storage: str = 'mcap') -> None:
        if storage not in STORAGES:
            raise BagError(f"storage '{storage}' must be one of {', '.join(STORAGES)}")
        self.path = Path(path)
        try:
            self.writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
            self.writer.open()
        except (WriterError, OSError) as err:
            raise BagError(f'cannot write bag {self.path}: {err}') from None
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.connections: Dict[str, Connection] = {}
        self.unflushed = 0

    def add_topic(self, topic: str, msgtype: str, offered: Sequence[QoSProfile]) -> None:
        """Register ``topic`` (absolute name) of ``msgtype`` with its publishers' QoS."""
        self.connections[topic] = self.writer.add_connection(
            topic, msgtype, typestore=self.typestore,
            offered_qos_profiles=[bag_qos(p) for p in offered])

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self.writer.write(self.connections[topic], timestamp_ns, data)
        self.unflushed += 1

    def counts(self) -> Dict[str, int]:
        """Messages written per topic."""
        return {topic: self.writer.counts[c.id] for topic, c in self.connections.items()}

    def flush(self) -> None:
        """Put every message written so far on disk in a form readers accept after a crash."""
        if not self.unflushed:
            return
        storage = self.writer.storage
        if isinstance(storage, McapWriter):
            storage.close_chunk()       # a complete chunk: readable without the summary
            storage.bio.flush()
        else:
            storage.conn.commit()
        self.unflushed = 0

    def close(self) -> None:
        """Write the summary (MCAP) and metadata.yaml; the bag is complete."""
        if self.writer.storage is not None:
            self.writer.close()


@dataclass
class BagRun:
    """A run read back from a bag: its samples, and each topic's type and message count."""

    path: Path
    collector: RunCollector
    topics: Dict[str, Tuple[str, int]]


def read_run(path: Path) -> BagRun:
    """Read a bag (its folder or its storage file) through the run's collector.

    A bag with ``/clock`` is a run in simulated time, so in lockstep. Raises BagError, in one
    line, for a path that is no readable bag or a bag without the topics the figures and metrics
    need.
    """
    path = Path(path)
    try:
        with Reader(path) as reader:
            topics = {c.topic: (c.msgtype, c.msgcount) for c in reader.connections}
            collector = RunCollector(lockstep=CLOCK in topics)
            handlers = _handlers_by_topic(path, list(topics), collector)
            for connection, _, data in reader.messages():
                if connection.topic in handlers:
                    handlers[connection.topic](bytes(data))
    except (ReaderError, OSError) as err:
        raise BagError(f'{path}: not a readable rosbag2 bag ({err})') from None
    return BagRun(path, collector, topics)


def _handlers_by_topic(path: Path, topics: List[str],
                       collector: RunCollector) -> Dict[str, Callable[[bytes], None]]:
    """Bag topic -> the collector's raw callback, matched on the last name component."""
    handlers = collector.raw_handlers()
    suffixes = [topic.rsplit('/', 1)[-1] for topic in topics]
    missing = [name for name in NEEDED_TOPICS if name not in suffixes]
    if missing:
        raise BagError(f"{path}: no topic {', '.join(missing)} in the bag (it has "
                       f"{', '.join(sorted(topics)) or 'none'}); a run needs "
                       f"{', '.join(NEEDED_TOPICS)}")
    twice = sorted(s for s in set(suffixes) if s in handlers and suffixes.count(s) > 1)
    if twice:
        raise BagError(f"{path}: topic '{twice[0]}' is in the bag more than once; "
                       'one joint per bag')
    return {topic: handlers[suffix] for topic, suffix in zip(topics, suffixes)
            if suffix in handlers}
