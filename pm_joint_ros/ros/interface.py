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

"""Names and message helpers of the public ROS interface (docs/design.md §7), for every node."""
from __future__ import annotations

import math
import os
from typing import Dict, List, Optional, Sequence, Tuple

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from trajectory_msgs.msg import JointTrajectory

from ..core.trajectory import TrajectoryPoint

JOINT_NAME = 'pm_joint'
JOINT_STATES = 'joint_states'
# The true state, beside the sensor's measurement on joint_states, when the sensor is not exact
TRUE_JOINT_STATES = 'true_joint_states'
VOLTAGE_COMMAND = 'voltage_command'
ACTUATOR_OUTPUT = 'actuator_output'
REFERENCE = 'reference'
CONTROLLER_STATE = 'controller_state'
CLOCK = '/clock'
JOINT_TRAJECTORY = '~/joint_trajectory'     # the controller's, as joint_trajectory_controller
CONTROLLER_STATE_LABELS = ('e1', 'e2', 'r', 'u_dc', 'u_dl', 'u_dr', 'g_hat', 'zeta',
                           'norm_Va', 'norm_Vb', 'norm_Wb')

# Reliable and deep enough that a monitor or a recorder keeps every message of a fast run: a
# writer drops a message not yet acknowledged once `depth` newer ones are written, and a
# listener starved of CPU for a while acknowledges late (1000, one second at 1 kHz, lost blocks
# beside two busy processes: docs/benchmarks.md). Fast DDS allocates the history as it fills.
STREAM_QOS = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
# What a control loop reads: only the newest message matters, a backlog would be a delay.
LATEST_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
# The same on a wall clock, best effort: a reliable reader that dies unannounced (SIGKILL) stays
# matched for its DDS lease (20 s) and leaves its writer holding every message since,
# unacknowledged; a new reliable reader of that writer then got nothing for 5-9.6 s, and the
# writer's publish blocked 0.2-0.33 s when the lease ran out (docs/design.md §8). A best effort
# reader holds back no writer, and a lost message is one period of the previous command or
# state, as a late one is. In lockstep every message is a step, so reliable there.
LATEST_BEST_EFFORT_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
# No QoS event handlers on the nodes' publishers: each one is two more entities in every wait of
# the executor (what that costs the lockstep: docs/benchmarks.md), and a subscriber asking for an
# incompatible QoS is told so on its own side. The nodes' subscriptions keep theirs, so that a
# publisher offering too little (best effort, in lockstep) is reported by the node that misses it.
QUIET_PUBLISHER = PublisherEventCallbacks(use_default_callbacks=False)
# The same for the listeners inside `sil` (monitor), which choose their QoS to match.
QUIET_SUBSCRIPTION = SubscriptionEventCallbacks(use_default_callbacks=False)


def control_qos(lockstep: bool) -> QoSProfile:
    """The QoS of a control loop's input: reliable in lockstep, best effort on a wall clock."""
    return LATEST_QOS if lockstep else LATEST_BEST_EFFORT_QOS


def quiet_publisher(node: Node, msg_type: type, topic: str, qos) -> Publisher:
    """A publisher of ``node`` without QoS event handlers (QUIET_PUBLISHER)."""
    return node.create_publisher(msg_type, topic, qos, event_callbacks=QUIET_PUBLISHER)


def quiet_node_internals(node: Node) -> None:
    """Take the QoS event handlers off what rclpy's Node makes itself, as QUIET_PUBLISHER does.

    Those are the ``/parameter_events`` publisher's and, under ``use_sim_time``, the time
    source's ``/clock`` subscription's: four of the twelve handlers of a lockstep pair, each in
    every wait of the executor (docs/benchmarks.md, the second pass).
    Both topics have rclpy's own publishers and subscribers on the other side, which keep theirs.
    """
    internal = [p for p in node.publishers if p.topic_name == '/parameter_events'] + \
        [s for s in node.subscriptions if s.topic_name == CLOCK]
    for entity in internal:
        for handler in entity.event_handlers:
            node.remove_waitable(handler)
            handler.destroy()
        entity.event_handlers.clear()


# A node inside a command (sil's monitor and recorder), configured by the command, not by ROS
# parameters: no parameter and type-description services, eight entities fewer in every wait.
UNSERVED_NODE = {'start_parameter_services': False}
UNSERVED_OVERRIDES = [Parameter('start_type_description_service', value=False)]


def heard(publisher: Publisher) -> bool:
    """Whether anyone subscribes: an output only for a listener is not built or sent otherwise.

    As image_transport's lazy publishers: a topic nobody reads would still cost a message build
    and a publish every step. A listener that comes gets the next message, as with any volatile
    topic.
    """
    return publisher.get_subscription_count() > 0


def keep_discovery_local() -> None:
    """Discovery on this host only, unless the user chose otherwise (README: Isolation)."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def stamp_of(nanoseconds: int) -> TimeMsg:
    """The stamp of a time in ns >= 0: ``Time(nanoseconds=...).to_msg()``, no Time built."""
    return TimeMsg(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def nanoseconds_of(stamp: TimeMsg) -> int:
    """A stamp in ns: ``Time.from_msg(stamp).nanoseconds``, no Time built."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def joint_state(stamp, position: float, velocity: Optional[float], effort: float,
                msg: Optional[JointState] = None) -> JointState:
    """``pm_joint``'s state; velocity None: an empty velocity array (no velocity sensor).

    ``msg``: a message of an earlier call, filled anew (a node's publisher of one per step
    builds none; rclpy serializes a message as it publishes it, so reusing it is safe).
    """
    if msg is None:
        msg = JointState()
        msg.name = [JOINT_NAME]
    msg.header.stamp = stamp
    msg.position = [position]
    msg.velocity = [] if velocity is None else [velocity]
    msg.effort = [effort]
    return msg


def read_joint(msg: JointState) -> Tuple[Optional[Tuple[float, Optional[float], float]], str]:
    """(position, velocity, effort) of ``pm_joint`` in ``msg``, or None and why not.

    The velocity is None when the message has none: sensor_msgs/JointState leaves an array empty
    for a quantity the joint does not measure.
    """
    names = list(msg.name)
    if JOINT_NAME not in names:
        return None, f"no joint '{JOINT_NAME}' in {names}"
    i = names.index(JOINT_NAME)
    if len(msg.position) <= i or (len(msg.velocity) <= i and len(msg.velocity) != 0):
        return None, (f'{len(names)} names but {len(msg.position)} positions and '
                      f'{len(msg.velocity)} velocities')
    effort = msg.effort[i] if len(msg.effort) > i else math.nan
    position = msg.position[i]
    velocity = msg.velocity[i] if len(msg.velocity) else None
    if not (math.isfinite(position) and (velocity is None or math.isfinite(velocity))):
        return None, f'non-finite state ({position}, {velocity})'
    return (position, velocity, effort), ''


def labelled_array(labels: Sequence[str], values: Sequence[float]) -> Float64MultiArray:
    """A Float64MultiArray whose layout dims name each entry (controller_state, design §7)."""
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label, size=1, stride=1) for label in labels]
    msg.data = [float(v) for v in values]
    return msg


DIAGNOSTICS = 'diagnostics'
DIAGNOSTICS_PERIOD = 1.0   # s of wall time between diagnostics messages


def diagnostics(node_name: str, stamp, counters: Dict[str, int],
                problem: str = '') -> DiagnosticArray:
    """One DiagnosticStatus for ``node_name`` with its counters; WARN with ``problem`` if any."""
    status = DiagnosticStatus(name=f'pm_joint_ros: {node_name}', hardware_id=JOINT_NAME,
                              level=DiagnosticStatus.WARN if problem else DiagnosticStatus.OK,
                              message=problem or 'ok',
                              values=[KeyValue(key=k, value=str(v)) for k, v in counters.items()])
    msg = DiagnosticArray(status=[status])
    msg.header.stamp = stamp
    return msg


def read_trajectory(msg: JointTrajectory) -> Tuple[Optional[List[TrajectoryPoint]], str]:
    """The points of ``pm_joint`` in ``msg``, or None and why not (their values unchecked)."""
    names = list(msg.joint_names)
    if JOINT_NAME not in names:
        return None, f"no joint '{JOINT_NAME}' in {names}"
    i, points = names.index(JOINT_NAME), []
    for k, p in enumerate(msg.points):
        sizes = (len(p.positions), len(p.velocities), len(p.accelerations))
        if sizes[0] != len(names) or any(n not in (0, len(names)) for n in sizes[1:]):
            return None, (f'point {k}: {len(names)} joints but {sizes[0]} positions, {sizes[1]} '
                          f'velocities and {sizes[2]} accelerations')
        points.append(TrajectoryPoint(
            p.time_from_start.sec + p.time_from_start.nanosec * 1e-9, p.positions[i],
            p.velocities[i] if sizes[1] else None, p.accelerations[i] if sizes[2] else None))
    return points, ''
