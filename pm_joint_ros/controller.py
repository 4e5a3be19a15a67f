"""Controller node: the adaptive NN law of Sec. III (or an ablation) at a fixed rate.

    controller --ros-args --params-file config/case1_deadzone.yaml [-p use_sim_time:=true]

Runs on a timer of the node's clock at ``control_rate`` (so it follows ``/clock`` under
``use_sim_time``), from the latest ``joint_states``; publishes ``voltage_command``, ``reference``
and the labelled ``controller_state``. Gains change with ``ros2 param set``; ``~/reset``
(std_srvs/Trigger) puts the adaptive weights back to their initial values.

The control law is evaluated at the state's own stamp (relative to the first state served), so
the reference and the error refer to the instant the state was sampled. Under simulated time a
state is served once the clock has reached its stamp, whether the timer tick or the state comes
first; that is the controller's half of the lockstep (the plant waits for each command).
"""
from __future__ import annotations

import math
import sys
from typing import Optional, Tuple

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger

from .core.control_law import AdaptiveController
from .core.parameters import (CONTROLLER_PARAMETERS, PLANT_PARAMETERS, ParameterError,
                              build_controller, build_gains, build_reference)
from .core.simulation import period_ns
from .interface import (CONTROLLER_STATE, CONTROLLER_STATE_LABELS, JOINT_STATES, REFERENCE,
                        STREAM_QOS, VOLTAGE_COMMAND, joint_state, keep_discovery_local,
                        labelled_array, read_joint)
from .ros_parameters import declare, on_change

WARN_EVERY = 2.0   # s between repeated warnings of one kind

State = Tuple[int, float, float]   # stamp (ns), position, velocity


class ControllerNode(Node):
    """Samples the joint at control_rate and publishes the control law's command."""

    def __init__(self, **kwargs) -> None:
        super().__init__('controller', **kwargs)
        self.values = declare(self, CONTROLLER_PARAMETERS,
                              shared=[s.name for s in PLANT_PARAMETERS])
        self.law: AdaptiveController = build_controller(self.values)
        self.reference = build_reference(self.values)
        self.period_ns = period_ns(float(self.values['control_rate']))
        self.dt = self.period_ns / 1e9
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        self.latest: Optional[State] = None
        self.served_ns = -1            # stamp of the last state the law was run on
        self.start_ns: Optional[int] = None
        self.ignored_states = 0
        self.resets = 0

        self.command_pub = self.create_publisher(Float64, VOLTAGE_COMMAND, STREAM_QOS)
        self.reference_pub = self.create_publisher(JointState, REFERENCE, STREAM_QOS)
        self.state_pub = self.create_publisher(Float64MultiArray, CONTROLLER_STATE, STREAM_QOS)
        self.create_subscription(JointState, JOINT_STATES, self.on_joint_states, STREAM_QOS)
        self.create_service(Trigger, '~/reset', self.on_reset)
        self.create_timer(self.dt, self.on_tick)
        on_change(self, CONTROLLER_PARAMETERS, self.values, check=build_gains,
                  apply=self._apply_gains)
        self.get_logger().info(
            f"{self.values['law']} law, preset {self.values['preset']}, "
            f"{self.values['control_rate']:g} Hz, {'simulated' if self.sim_time else 'wall'} time")

    def _apply_gains(self, values) -> None:
        self.law.gains = build_gains(values)
        self.get_logger().info('gains updated')

    def on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.law.reset()
        self.resets += 1
        response.success = True
        response.message = 'adaptive weights and zeta set back to their initial values'
        self.get_logger().info(response.message)
        return response

    def on_joint_states(self, msg: JointState) -> None:
        joint, why = read_joint(msg)
        if joint is None:
            self.ignored_states += 1
            self.get_logger().warning(f'ignored joint_states: {why} ({self.ignored_states} so '
                                      'far)', throttle_duration_sec=WARN_EVERY)
            return
        self.latest = (Time.from_msg(msg.header.stamp).nanoseconds, joint[0], joint[1])
        if self.sim_time:
            self._serve_if_due()

    def on_tick(self) -> None:
        if self.sim_time:
            self._serve_if_due()
        elif self.latest is not None:
            self.serve(self.latest)

    def _serve_if_due(self) -> None:
        """Serve the latest state once, when the simulated clock has reached its stamp."""
        if self.latest is None:
            return
        stamp = self.latest[0]
        if stamp > self.served_ns and stamp <= self.get_clock().now().nanoseconds:
            self.serve(self.latest)

    def serve(self, state: State) -> None:
        """Run the law on one sampled state and publish its outputs."""
        stamp_ns, y1, y2 = state
        if self.start_ns is None:
            self.start_ns = 0 if self.sim_time else stamp_ns
        self.served_ns = stamp_ns
        t = (stamp_ns - self.start_ns) / 1e9
        ref = self.reference.sample(t)
        out = self.law.step(y1, y2, ref, self.dt)
        self.command_pub.publish(Float64(data=out.u))
        stamp = Time(nanoseconds=stamp_ns).to_msg()
        self.reference_pub.publish(joint_state(stamp, ref.position, ref.velocity,
                                               ref.acceleration))
        norms = self.law.norms()
        self.state_pub.publish(labelled_array(CONTROLLER_STATE_LABELS, (
            out.e1, out.e2, out.r, out.u_dc, out.u_dl, out.u_dr, out.g_hat,
            *(math.nan if norms[k] is None else norms[k]
              for k in ('zeta', 'norm_Va', 'norm_Vb', 'norm_Wb')))))


def main(args=None) -> int:
    keep_discovery_local()
    rclpy.init(args=args)
    node = None
    try:
        node = ControllerNode()
        rclpy.spin(node)
    except ParameterError as err:
        print(f'controller: {err}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
