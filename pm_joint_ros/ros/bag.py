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

import numpy as np
from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from rosbags.interfaces import (Connection, Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.errors import ReaderError, WriterError
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ..core.recording import Recording
from .interface import (CLOCK, JOINT_NAME, JOINT_STATES, VOLTAGE_COMMAND, nanoseconds_of,
                        read_joint)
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


def find_bag(path: Path) -> Path:
    """The bag a path names: itself, or the one bag folder inside a run folder."""
    if path.is_file() or (path / 'metadata.yaml').is_file():
        return path
    if path.is_dir():
        bags = sorted(p.parent for p in path.glob('*/metadata.yaml'))
        if len(bags) == 1:
            return bags[0]
        if bags:
            raise BagError(f"{path}: {len(bags)} bags in it ({', '.join(b.name for b in bags)});"
                           ' name one')
        raise BagError(f'{path}: no bag in it (record the run with sil --record)')
    raise BagError(f'{path}: no such file or folder')


def read_recording(path: Path) -> Recording:
    """What a real joint gives, from a bag or a run folder: commands and measured angles.

    Only ``voltage_command`` and ``joint_states`` are read, never the ground truth
    (``true_joint_states``, ``actuator_output``).

    The k-th command is paired with the k-th state, as the controller answers each state with one
    command (in lockstep exactly); t_k is the state's stamp, and a state published again with the
    same stamp (the lockstep's repeat) counts once. BagError, in one line, for a path
    that is no bag or a bag without either topic or without a sample of ``pm_joint``.
    """
    bag = find_bag(Path(path))
    states: List[Tuple[int, float, bool]] = []
    commands: List[float] = []
    try:
        with Reader(bag) as reader:
            by_suffix = {c.topic.rsplit('/', 1)[-1]: c for c in reader.connections}
            missing = [t for t in (JOINT_STATES, VOLTAGE_COMMAND) if t not in by_suffix]
            if missing:
                raise BagError(f"{bag}: no topic {', '.join(missing)} in the bag (it has "
                               f"{', '.join(sorted(c.topic for c in reader.connections))}); "
                               f'identification needs {JOINT_STATES} and {VOLTAGE_COMMAND}')
            wanted = [by_suffix[JOINT_STATES], by_suffix[VOLTAGE_COMMAND]]
            for connection, _, data in reader.messages(connections=wanted):
                if connection is wanted[1]:
                    commands.append(deserialize_message(bytes(data), Float64).data)
                    continue
                msg = deserialize_message(bytes(data), JointState)
                joint, _ = read_joint(msg)
                if joint is not None:
                    states.append((nanoseconds_of(msg.header.stamp), joint[0],
                                   joint[1] is not None))
    except (ReaderError, OSError) as err:
        raise BagError(f'{bag}: not a readable rosbag2 bag ({err})') from None
    states = sorted({stamp: (stamp, position, velocity)
                     for stamp, position, velocity in reversed(states)}.values())
    count = min(len(states), len(commands))
    if count < 2:
        raise BagError(f'{bag}: {len(states)} samples of {JOINT_NAME} on {JOINT_STATES} and '
                       f'{len(commands)} on {VOLTAGE_COMMAND}: a recording needs both')
    stamps = np.array([s[0] for s in states[:count]], dtype=float) / 1e9
    name = bag.parent.name if bag.name == 'bag' else bag.stem
    return Recording(name, stamps, np.array(commands[:count]),
                     np.array([s[1] for s in states[:count]]),
                     all(s[2] for s in states[:count]))
