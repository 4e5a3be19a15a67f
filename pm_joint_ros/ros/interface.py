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
from typing import Dict, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

JOINT_NAME = 'pm_joint'
JOINT_STATES = 'joint_states'
VOLTAGE_COMMAND = 'voltage_command'
ACTUATOR_OUTPUT = 'actuator_output'
REFERENCE = 'reference'
CONTROLLER_STATE = 'controller_state'
CLOCK = '/clock'
CONTROLLER_STATE_LABELS = ('e1', 'e2', 'r', 'u_dc', 'u_dl', 'u_dr', 'g_hat', 'zeta',
                           'norm_Va', 'norm_Vb', 'norm_Wb')

# Reliable and deep enough that a monitor or a recorder keeps every message of a fast run: a
# writer drops a message not yet acknowledged once `depth` newer ones are written, and a
# listener starved of CPU for a while acknowledges late (1000, one second at 1 kHz, lost blocks
# beside two busy processes: docs/benchmarks.md). Fast DDS allocates the history as it fills.
STREAM_QOS = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
# What a control loop reads: only the newest message matters, a backlog would be a delay.
LATEST_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


def keep_discovery_local() -> None:
    """Discovery on this host only, unless the user chose otherwise (README: Isolation)."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def joint_state(stamp, position: float, velocity: float, effort: float) -> JointState:
    msg = JointState()
    msg.header.stamp = stamp
    msg.name = [JOINT_NAME]
    msg.position = [position]
    msg.velocity = [velocity]
    msg.effort = [effort]
    return msg


def read_joint(msg: JointState) -> Tuple[Optional[Tuple[float, float, float]], str]:
    """(position, velocity, effort) of ``pm_joint`` in ``msg``, or None and why not."""
    names = list(msg.name)
    if JOINT_NAME not in names:
        return None, f"no joint '{JOINT_NAME}' in {names}"
    i = names.index(JOINT_NAME)
    if len(msg.position) <= i or len(msg.velocity) <= i:
        return None, (f'{len(names)} names but {len(msg.position)} positions and '
                      f'{len(msg.velocity)} velocities')
    effort = msg.effort[i] if len(msg.effort) > i else math.nan
    position, velocity = msg.position[i], msg.velocity[i]
    if not (math.isfinite(position) and math.isfinite(velocity)):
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
