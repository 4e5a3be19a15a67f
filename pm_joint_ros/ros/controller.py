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

"""Controller node: the adaptive NN law of Sec. III (or an ablation) at a fixed rate.

    controller --ros-args --params-file config/case1_deadzone.yaml [-p use_sim_time:=true]

Serves the latest ``joint_states`` (as it arrives, at most once in each period of a timer at
``control_rate`` in wall-clock time; as each state arrives under ``use_sim_time``, see below);
publishes ``voltage_command``, ``reference``, the labelled ``controller_state`` (these two only
while someone subscribes) and, once a second, ``diagnostics`` with its counters. Gains change with
``ros2 param set``; ``~/reset`` (std_srvs/Trigger) puts the adaptive weights back to their initial
values. A ``trajectory_msgs/JointTrajectory`` on ``~/joint_trajectory`` (joint ``pm_joint``)
replaces the reference from its header stamp on (0: from when it arrives), as
joint_trajectory_controller takes it (``core/trajectory.py``); a refused one leaves it as it is.

The law adapts only on a closed loop (``core/closed_loop_watch.py``): it commands but learns
nothing while no subscription is matched on ``voltage_command`` or a restarted plant does not
subscribe yet, and a ``joint_states`` stream that comes back after a gap, after its
``state_timeout`` or from a restarted plant starts the adaptation again (``restart_from``) and
the reference from the joint's state (``restart_rejoin``), with one log line and the counters
``adaptation_restarts`` and ``adaptation_holds``.

The control law is evaluated at the state's own stamp (relative to the first state served), so
the reference and the error refer to the instant the state was sampled. In wall-clock time a
state is served as it arrives and the timer keeps a command in every period: again what the last
state gave when no new one came (on_tick says why); under simulated time each state is served as it
arrives, its stamp being the instant the plant's clock stands at: that is the controller's half of
the lockstep (the plant waits for each command), with no timer tick per step.
"""
from __future__ import annotations

import math
import sys
from typing import Dict, FrozenSet, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from ..core.closed_loop_watch import RestartFrom, Verdict
from ..core.control_law import ControlOutput, LawSnapshot
from ..core.parameters import (CONTROLLER_PARAMETERS, PLANT_PARAMETERS,
                               build_closed_loop_watch, build_controller,
                               build_controller_options, build_estimating_controller,
                               build_gains, build_reference)
from ..core.reference import ReferenceSample, rejoined
from ..core.safeguard import SafeguardedController
from ..core.simulation import period_ns
from ..core.trajectory import TrajectoryError, TrajectoryReference
from .node_main import run_node
from .interface import (CONTROLLER_STATE, CONTROLLER_STATE_LABELS, DIAGNOSTICS,
                        DIAGNOSTICS_PERIOD, JOINT_STATES, JOINT_TRAJECTORY, REFERENCE,
                        QUIET_SUBSCRIPTION, STREAM_QOS, VOLTAGE_COMMAND, control_qos, diagnostics,
                        heard, joint_state, labelled_array, quiet_node_internals, quiet_publisher,
                        nanoseconds_of, read_joint, read_trajectory, stamp_of)
from .parameters import declare, on_change

WARN_EVERY = 2.0   # s between repeated warnings of one kind
SIM_TIMEOUT_CHECK = 0.1   # s of simulated time between looks for a state time-out
# s of steady time between looks at voltage_command's subscriptions (a look costs about 15 us)
SUBSCRIBER_CHECK = 0.02

StampedState = Tuple[int, float, Optional[float]]   # stamp (ns), position, velocity or None


class ControllerNode(Node):
    """Samples the joint at control_rate and publishes the control law's command."""

    def __init__(self, **kwargs) -> None:
        super().__init__('controller', **kwargs)
        self.values = declare(self, CONTROLLER_PARAMETERS,
                              shared=[s.name for s in PLANT_PARAMETERS])
        self.options = build_controller_options(self.values)
        self.safeguard = SafeguardedController(build_controller(self.values))
        # the law behind the controller's view of the state (measured velocity, or observer)
        self.controller = build_estimating_controller(self.values, self.safeguard)
        self.reference = build_reference(self.values)
        self.period_ns = period_ns(self.options.control_rate)
        self.dt = self.period_ns / 1e9
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        self.watch = build_closed_loop_watch(self.values, lockstep=self.sim_time)
        self.restart_from = RestartFrom(self.watch.settings.restart_from)
        self.tracked: Optional[LawSnapshot] = None   # the adaptive state when it last tracked
        self.adapting = True     # the latest verdict: whether the law adapts on the next serve
        # a new stream: the next serve joins the reference from the joint's state (a new plant
        # starts where it starts, not where the reference has gone meanwhile)
        self.rejoin = False
        self.latest: Optional[StampedState] = None
        self.latest_received: Optional[Time] = None   # node-clock time of the latest valid state
        self.served_ns = -1            # stamp of the last state the law was run on
        self.served_on_arrival = False      # wall time: a state was, since the last tick
        self.arrival_spacing_ns = 3 * self.period_ns // 4   # newer than this: served on arrival
        self.start_ns: Optional[int] = None
        self.stale = False
        # what the last state gave: command, stamp, reference, law output (on_tick holds it)
        self.last_published: Optional[Tuple[Float64, int, ReferenceSample, ControlOutput]] = None
        self.counters: Dict[str, int] = {'ignored_states': 0, 'state_timeouts': 0,
                                         'numeric_resets': 0, 'resets': 0, 'trajectories': 0,
                                         'refused_trajectories': 0, 'adaptation_restarts': 0,
                                         'adaptation_holds': 0}

        self.command_pub = quiet_publisher(self, Float64, VOLTAGE_COMMAND, STREAM_QOS)
        self.reference_pub = quiet_publisher(self, JointState, REFERENCE, STREAM_QOS)
        self.reference_msg = joint_state(stamp_of(0), 0.0, 0.0, 0.0)     # filled for each one
        self.state_pub = quiet_publisher(self, Float64MultiArray, CONTROLLER_STATE, STREAM_QOS)
        self.state_msg = labelled_array(CONTROLLER_STATE_LABELS,     # its layout, built once
                                        [0.0] * len(CONTROLLER_STATE_LABELS))
        self.diagnostics_pub = quiet_publisher(self, DiagnosticArray, DIAGNOSTICS, 10)
        self.create_subscription(JointState, JOINT_STATES, self.on_joint_states,
                                 control_qos(self.sim_time))
        self.create_service(Trigger, '~/reset', self.on_reset)
        # quiet: a trajectory's publisher is told of an incompatible QoS on its own side
        self.create_subscription(JointTrajectory, JOINT_TRAJECTORY, self.on_trajectory, 10,
                                 event_callbacks=QUIET_SUBSCRIPTION)
        if self.sim_time:       # lockstep: a state is served as it arrives (on_joint_states)
            self.create_timer(SIM_TIMEOUT_CHECK, self._state_timed_out)
        else:
            self.create_timer(self.dt, self.on_tick)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(DIAGNOSTICS_PERIOD, self.publish_diagnostics, clock=steady)
        self.subscribers = 0       # matched on voltage_command at the last look (wall time)
        if not self.sim_time:
            self._look_at_subscribers()
            self.create_timer(SUBSCRIBER_CHECK, self._look_at_subscribers, clock=steady)
        on_change(self, CONTROLLER_PARAMETERS, self.values, check=self._check_changes,
                  apply=self._apply_changes)
        quiet_node_internals(self)
        self.get_logger().info(
            f'{self.options.law} law, preset {self.options.preset}, '
            f"{self.options.control_rate:g} Hz, {'simulated' if self.sim_time else 'wall'} time")

    @property
    def adaptive(self):
        """The control law with its adaptive state."""
        return self.safeguard.adaptive

    @staticmethod
    def _check_changes(values) -> None:
        build_controller_options(values)
        build_gains(values)

    def _apply_changes(self, values) -> None:
        self.options = build_controller_options(values)
        self.adaptive.gains = build_gains(values)
        self.get_logger().info('parameters updated')

    def on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.controller.reset()
        self.tracked = None          # a reset says the joint is new: nothing of it tracked yet
        self.counters['resets'] += 1
        response.success = True
        response.message = ('adaptive weights, zeta and the observer set back to their initial '
                            'values')
        self.get_logger().info(response.message)
        self.publish_diagnostics()
        return response

    def on_trajectory(self, msg: JointTrajectory) -> None:
        """Follow a trajectory from its header stamp (0: from now on), or refuse it."""
        points, why = read_trajectory(msg)
        stamp_ns = nanoseconds_of(msg.header.stamp) or \
            self.get_clock().now().nanoseconds
        origin = self.start_ns if self.start_ns is not None else (0 if self.sim_time else None)
        start = (stamp_ns - origin) / 1e9 if origin is not None else 0.0
        try:
            if points is None:
                raise TrajectoryError(why)
            self.reference = TrajectoryReference(points, start, self.reference)
        except TrajectoryError as err:
            self._refuse('refused_trajectories',
                         f'refused joint_trajectory: {err} (the reference stays)')
            return
        self.counters['trajectories'] += 1
        self.get_logger().info(f'following a joint_trajectory of {len(points)} points from '
                               f't = {start:.3f} s to {self.reference.end:.3f} s')

    def _refuse(self, counter: str, what: str) -> None:
        """Count a refused input and say so in one line, throttled (it may come at 1 kHz)."""
        self.counters[counter] += 1
        self.get_logger().warning(f'{what} ({self.counters[counter]} so far)',
                                  throttle_duration_sec=WARN_EVERY)

    def _look_at_subscribers(self) -> None:
        self.subscribers = self.command_pub.get_subscription_count()
        self.watch.subscribers(self.subscribers)

    def _state_writers(self) -> FrozenSet[Tuple[int, ...]]:
        """The writers of joint_states the ROS graph knows now, by GID."""
        return frozenset(tuple(writer.endpoint_gid)
                         for writer in self.get_publishers_info_by_topic(JOINT_STATES))

    def on_joint_states(self, msg: JointState) -> None:
        joint, why = read_joint(msg)
        if joint is not None and joint[1] is None and self.controller.needs_velocity:
            joint, why = None, "no velocity, and velocity_source is 'measured'"
        if joint is None:
            self._refuse('ignored_states', f'ignored joint_states: {why}')
            return
        stamp_ns = nanoseconds_of(msg.header.stamp)
        self._judge(self.watch.state(stamp_ns, self.subscribers, self._state_writers,
                                     after_timeout=self.stale), stamp_ns)
        self.latest = (stamp_ns, joint[0], joint[1])
        self.latest_received = self.get_clock().now()
        if self.stale:
            self.stale = False
            self.get_logger().info('valid joint_states are back: commanding again')
        if self.sim_time and self.latest[0] > self.served_ns:
            self.serve(self.latest)
        elif not self.sim_time and not self.served_on_arrival and \
                self.latest[0] - self.served_ns >= self.arrival_spacing_ns:
            self.serve(self.latest)     # as it arrives: no wait for the tick's phase
            self.served_on_arrival = True

    def _judge(self, verdict: Verdict, stamp_ns: int) -> None:
        """Start the adaptation again on a new stream; say when it is held and resumed."""
        if verdict.restart:
            self._restart(verdict, stamp_ns)
        if verdict.adapts == self.adapting:
            return
        self.adapting = verdict.adapts
        if verdict.adapts:
            self.get_logger().info('voltage_command is heard: adapting again',
                                   throttle_duration_sec=WARN_EVERY)
            return
        self.counters['adaptation_holds'] += 1
        self.get_logger().warning(f'adaptation held: {self._why_held()} '
                                  f"({self.counters['adaptation_holds']} so far)",
                                  throttle_duration_sec=WARN_EVERY)

    def _why_held(self) -> str:
        return 'no subscription matched on voltage_command' if self.subscribers == 0 else \
            'a restarted plant has not subscribed voltage_command yet'

    def _restart(self, verdict: Verdict, stamp_ns: int) -> None:
        """A new stream: the adaptive state from when it last tracked (or the initial one)."""
        self.controller.reset()         # the law and the observers, whose state was the old one's
        start = 'the initial weights'
        if self.restart_from is RestartFrom.TRACKED and self.tracked is not None:
            self.adaptive.restore(self.tracked)
            start = 'the last state that tracked'
        self.served_ns = -1
        self.last_published = None
        self.rejoin = True
        self.counters['adaptation_restarts'] += 1
        what = 'a restarted plant' if verdict.new_writer else 'a gap'
        self.get_logger().warning(
            f'joint_states comes back after {what} (stamp {stamp_ns / 1e9:.3f} s): the '
            f'adaptation starts again from {start}, the reference from the joint '
            f"({self.counters['adaptation_restarts']} so far)", throttle_duration_sec=WARN_EVERY)

    def on_tick(self) -> None:
        """Wall-clock time: a command in every period.

        A state is served as it arrives (on_joint_states) when it is at least 3/4 of a period newer
        than the last one served and no other was served on arrival since the last tick, so the
        command does not wait for the tick's phase against the plant's (up to a period:
        case1_valve's tuned loop, offline, went from 7.8e-5 to 1.5e-3 rad with one period of delay
        at 500 Hz), and the law runs at most once a period. A state left unserved (a plant
        publishing faster than the control rate, or two states in one period) is served here. When
        no new state came in the period, the law does not run again on the one it has used: it
        would adapt twice on one measurement and pair a stale state with a newer reference (on
        physical.yaml that chattered at 2000 V/s). The tick re-publishes what the last state gave
        instead, so the valve gets a command every period: a zero-order hold of the controller's
        output, as a sampled controller behind a slower sensor holds it.
        """
        arrived, self.served_on_arrival = self.served_on_arrival, False
        if self._state_timed_out() or self.latest is None or arrived:
            return
        if self.latest[0] > self.served_ns:
            self.serve(self.latest)
        elif self.last_published is not None:
            self._publish_outputs(*self.last_published)

    def _state_timed_out(self) -> bool:
        """No valid state for state_timeout: publish 0 V once, warn once, and wait."""
        timeout = self.options.state_timeout
        if self.stale or self.latest_received is None or timeout <= 0.0:
            return self.stale
        age = (self.get_clock().now() - self.latest_received).nanoseconds / 1e9
        if age <= timeout:
            return False
        self.stale = True
        self.counters['state_timeouts'] += 1
        self.command_pub.publish(Float64(data=0.0))
        self.get_logger().warning(f'no valid joint_states for {age:.2f} s: stopped commanding '
                                  '(published 0 V)')
        self.publish_diagnostics()
        return True

    def serve(self, state: StampedState) -> None:
        """Run the law on one sampled state, at its stamp, and publish its outputs."""
        stamp_ns, y1, y2 = state
        if self.start_ns is None:
            self.start_ns = 0 if self.sim_time else stamp_ns
        self.served_ns = stamp_ns
        t = (stamp_ns - self.start_ns) / 1e9
        if self.rejoin:       # a restarted plant is at rest (0) when no velocity is measured
            self.rejoin = False
            self.reference = rejoined(self.reference, t, y1, 0.0 if y2 is None else y2,
                                      self.watch.settings.restart_rejoin)
        ref = self.reference.sample(t)
        resets = self.safeguard.numeric_resets
        self.adaptive.held = not self.adapting
        out = self.controller.step(y1, y2, ref, self.dt)
        if self.watch.tracked(stamp_ns, out.e1, self.adapting):
            self.tracked = self.adaptive.snapshot()
        if self.safeguard.numeric_resets != resets:
            self.counters['numeric_resets'] = self.safeguard.numeric_resets
            self.get_logger().error('the adaptive state became non-finite: weights reset, pd law '
                                    'used for this step', throttle_duration_sec=WARN_EVERY)
        self.last_published = (Float64(data=out.u), stamp_ns, ref, out)
        self._publish_outputs(*self.last_published)

    def _publish_outputs(self, command: Float64, stamp_ns: int, ref: ReferenceSample,
                         out: ControlOutput) -> None:
        """The command; the reference and controller_state to whoever listens (``heard``)."""
        self.command_pub.publish(command)
        if heard(self.reference_pub):
            self.reference_pub.publish(joint_state(stamp_of(stamp_ns), ref.position,
                                                   ref.velocity, ref.acceleration,
                                                   self.reference_msg))
        if heard(self.state_pub):
            norms = self.adaptive.norms()
            self.state_msg.data = [out.e1, out.e2, out.r, out.u_dc, out.u_dl, out.u_dr,
                                   out.g_hat, *(math.nan if norms[k] is None else norms[k]
                                                for k in ('zeta', 'norm_Va', 'norm_Vb',
                                                          'norm_Wb'))]
            self.state_pub.publish(self.state_msg)

    def publish_diagnostics(self) -> None:
        problem = 'no valid joint_states: not commanding' if self.stale else \
            '' if self.adapting else f'adaptation held: {self._why_held()}'
        self.diagnostics_pub.publish(diagnostics(self.get_name(), self.get_clock().now().to_msg(),
                                                 self.counters, problem))


def main(args=None) -> int:
    return run_node('controller', ControllerNode, CONTROLLER_PARAMETERS, args)


if __name__ == '__main__':
    sys.exit(main())
