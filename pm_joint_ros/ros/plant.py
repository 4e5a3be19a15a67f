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

"""Plant-simulator node: the PM joint behind its valve limit and unknown dead-zone.

    plant --ros-args --params-file config/case1_deadzone.yaml [-p time_mode:=sim]

Subscribes ``voltage_command`` (std_msgs/Float64, the actuator input u in V), holds it, applies
the input limit and the dead-zone, and publishes ``joint_states`` and ``actuator_output`` (and,
behind a sensor that is not exact, ``true_joint_states``; these two only while someone
subscribes).
In ``sim`` time mode it owns ``/clock`` and advances one control period per command received
(lockstep); in ``wall`` mode it integrates on a wall timer.
"""
from __future__ import annotations

import math
import sys
from typing import Optional

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ..core.model import advance
from ..core.model import PhysicalPlant
from ..core.parameters import (CONTROLLER_PARAMETERS, PLANT_PARAMETERS, build_plant,
                               build_plant_options)
from ..core.sensor import Sensor
from ..core.simulation import period_ns
from .interface import (ACTUATOR_OUTPUT, CLOCK, DIAGNOSTICS, DIAGNOSTICS_PERIOD, JOINT_STATES,
                        STREAM_QOS, TRUE_JOINT_STATES, VOLTAGE_COMMAND, control_qos,
                        diagnostics, heard, joint_state, quiet_node_internals, quiet_publisher,
                        stamp_of)
from .node_main import run_node
from .parameters import declare, on_change

RESEND_AFTER = 0.2     # s of wall time: re-publish the state if no command came (lockstep)
PACING_PERIOD = 1e-3   # s of wall time between looks whether a paced state is due
WATCH_PERIOD = 0.02    # s of wall time between looks for the start and for a lost command
WARN_EVERY = 2.0       # s between repeated warnings of one kind


class PlantNode(Node):
    """Integrates the core plant; see the module docstring for the interface."""

    def __init__(self, **kwargs) -> None:
        super().__init__('plant', **kwargs)
        self.values = declare(self, PLANT_PARAMETERS,
                              shared=[s.name for s in CONTROLLER_PARAMETERS])
        self.options = build_plant_options(self.values)
        self.setup = build_plant(self.values)
        self.sim_mode = self.options.time_mode == 'sim'
        self.period_ns = period_ns(self.options.control_rate)
        self.state = self.setup.initial_state
        self.sensor = Sensor(self.setup.sensor)
        self.measurement = self.sensor.measure(*self.state)    # of the state now, once each
        self.t_ns = 0                       # simulated time since start
        self.output = self.setup.actuator.output(0.0)
        self.counters = {'refused_commands': 0, 'clipped_commands': 0, 'command_timeouts': 0,
                         'pressure_clamped_commands': 0}
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.last_command_wall = self.steady.now()
        self.timed_out = False
        self.awaiting_command = False       # lockstep: a state is out, its command not yet in

        self.state_pub = quiet_publisher(self, JointState, JOINT_STATES, STREAM_QOS)
        self.state_msg = joint_state(stamp_of(0), 0.0, None, 0.0)    # filled for each state
        self.output_pub = quiet_publisher(self, Float64, ACTUATOR_OUTPUT, STREAM_QOS)
        self.diagnostics_pub = quiet_publisher(self, DiagnosticArray, DIAGNOSTICS, 10)
        # the true state beside the measurement, for metrics and recordings (not with an exact
        # sensor: joint_states is the truth then)
        self.truth_pub = None if self.setup.sensor.exact else \
            quiet_publisher(self, JointState, TRUE_JOINT_STATES, STREAM_QOS)
        self.create_timer(DIAGNOSTICS_PERIOD, self.publish_diagnostics, clock=self.steady)
        self.create_subscription(Float64, VOLTAGE_COMMAND, self.on_command,
                                 control_qos(self.sim_mode))
        on_change(self, PLANT_PARAMETERS, self.values, check=build_plant,
                  apply=self._apply_parameters)
        if self.sim_mode:
            self.clock_pub = quiet_publisher(self, ClockMsg, CLOCK, 10)
            self.clock_msg = ClockMsg()
            self.waiting_since = self.steady.now()
            self.pending: Optional[int] = None   # wall ns at which the next state is due
            self.wall_start = self.steady.now()
            self.started = False
            # 1 ms to pace a real-time factor; otherwise it only starts the run and re-sends
            self.sim_timer = self.create_timer(self._sim_timer_period(), self.on_sim_timer,
                                               clock=self.steady)
        else:
            self.last_step_wall = self.steady.now()
            self.create_timer(1.0 / self.options.publish_rate, self.on_wall_timer,
                              clock=self.steady)
        quiet_node_internals(self)
        self.get_logger().info(
            f'{self.options.model} plant, dead-zone [{self.setup.actuator.deadzone.lower:g}, '
            f'{self.setup.actuator.deadzone.upper:g}] V, {self.options.time_mode} time')

    def _apply_parameters(self, values) -> None:
        self.options = build_plant_options(values)
        self.setup = build_plant(values)
        if self.sim_mode:
            self.sim_timer.timer_period_ns = int(self._sim_timer_period() * 1e9)

    def _sim_timer_period(self) -> float:
        return PACING_PERIOD if self.options.real_time_factor > 0.0 else WATCH_PERIOD

    # commands ---------------------------------------------------------------------------
    def on_command(self, msg: Float64) -> None:
        u = msg.data
        if not math.isfinite(u):
            self.counters['refused_commands'] += 1
            self.get_logger().warning(
                f'refused non-finite voltage_command {u} '
                f"({self.counters['refused_commands']} so far): applying 0 V",
                throttle_duration_sec=WARN_EVERY)
            u = 0.0
        elif self.setup.actuator.saturate(u) != u:
            self.counters['clipped_commands'] += 1
            self.get_logger().warning(
                f'voltage_command {u:.4g} V beyond the input limit '
                f"{self.setup.actuator.limit:g} V is clipped "
                f"({self.counters['clipped_commands']} so far)", throttle_duration_sec=WARN_EVERY)
        if self.sim_mode and not self.awaiting_command:
            return          # lockstep: one command per published state; this one is extra
        self.output = self.setup.actuator.output(u)
        if isinstance(self.setup.plant, PhysicalPlant) and \
                self.setup.plant.pressure_clamped(self.output):
            self.counters['pressure_clamped_commands'] += 1
        if heard(self.output_pub):
            self.output_pub.publish(Float64(data=self.output))
        self.last_command_wall = self.steady.now()
        if self.timed_out:
            self.timed_out = False
            self.get_logger().info('voltage_command is back')
        if self.sim_mode:
            self.step_lockstep()

    # simulated time: lockstep ----------------------------------------------------------------
    def step_lockstep(self) -> None:
        """Advance one control period with the command just received, then publish t_{k+1}."""
        self.awaiting_command = False
        self.state = advance(self.setup.plant, self.state, self.output, self.t_ns / 1e9,
                             self.period_ns / 1e9, self.setup.integration_step)
        self.t_ns += self.period_ns
        self.measurement = self.sensor.measure(*self.state)
        rtf = self.options.real_time_factor
        if rtf > 0.0:
            self.pending = self.wall_start.nanoseconds + int(self.t_ns / rtf)
            self.on_sim_timer()
        else:
            self.publish_state()

    def ready_to_start(self) -> bool:
        """Lockstep starts once the controller (and any listener asked for) is connected."""
        wanted = self.options.start_subscribers
        return (self.state_pub.get_subscription_count() >= wanted
                and self.output_pub.get_subscription_count() >= wanted - 1
                and self.count_publishers(VOLTAGE_COMMAND) > 0)

    def on_sim_timer(self) -> None:
        now = self.steady.now()
        if not self.started:
            if self.ready_to_start():
                self.started = True
                self.wall_start = now
                self.publish_state()
        elif self.pending is not None:
            if now.nanoseconds >= self.pending:
                self.pending = None
                self.publish_state()
        elif self.awaiting_command and \
                (now - self.waiting_since).nanoseconds > RESEND_AFTER * 1e9:
            self.publish_state()      # a command may be lost to discovery: ask again

    def publish_state(self) -> None:
        stamp = stamp_of(self.t_ns)
        self.waiting_since = self.steady.now()
        self.awaiting_command = True
        self._publish_joint(stamp)
        self.clock_msg.clock = stamp
        self.clock_pub.publish(self.clock_msg)

    def _publish_joint(self, stamp) -> None:
        """joint_states with the measurement (and true_joint_states with the truth)."""
        effort = self.setup.plant.drive(self.state[0], self.output)
        self.state_pub.publish(joint_state(stamp, self.measurement.position,
                                           self.measurement.velocity, effort, self.state_msg))
        if self.truth_pub is not None and heard(self.truth_pub):
            self.truth_pub.publish(joint_state(stamp, self.state[0], self.state[1], effort))

    # wall-clock time --------------------------------------------------------------------
    def on_wall_timer(self) -> None:
        now = self.steady.now()
        elapsed = (now - self.last_step_wall).nanoseconds / 1e9
        self.last_step_wall = now
        timeout = self.options.command_timeout
        idle = (now - self.last_command_wall).nanoseconds / 1e9
        if timeout > 0.0 and idle > timeout and not self.timed_out:
            self.timed_out = True
            self.counters['command_timeouts'] += 1
            self.output = self.setup.actuator.output(0.0)
            self.get_logger().warning(f'no voltage_command for {idle:.2f} s: applying 0 V')
            self.publish_diagnostics()
        if elapsed > 0.0:
            self.state = advance(self.setup.plant, self.state, self.output, self.t_ns / 1e9,
                                 elapsed, self.setup.integration_step)
            self.t_ns += int(elapsed * 1e9)
        self.measurement = self.sensor.measure(*self.state)
        self._publish_joint(self.get_clock().now().to_msg())

    def publish_diagnostics(self) -> None:
        problem = 'no voltage_command: applying 0 V' if self.timed_out else ''
        stamp = stamp_of(self.t_ns) if self.sim_mode else \
            self.get_clock().now().to_msg()
        self.diagnostics_pub.publish(diagnostics(self.get_name(), stamp, self.counters, problem))


def main(args=None) -> int:
    return run_node('plant', PlantNode, PLANT_PARAMETERS, args)


if __name__ == '__main__':
    sys.exit(main())
