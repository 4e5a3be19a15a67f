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

"""A JointTrajectory on the controller's ~/joint_trajectory replaces its reference, in lockstep."""
import math

import numpy as np
import pytest
from builtin_interfaces.msg import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from pm_joint_ros.core.reference import Sine
from pm_joint_ros.core.trajectory import TrajectoryPoint, TrajectoryReference
from pm_joint_ros.ros.controller import ControllerNode
from pm_joint_ros.ros.monitor import SilMonitor
from pm_joint_ros.ros.plant import PlantNode
from pm_joint_ros.ros.spinning import shut_down, spin_until

from ros_harness import ros_context
from scenario_runs import CONFIG, rms_between

CASE1 = CONFIG / 'case1_deadzone.yaml'
# From the sine's start (0, 1 rad/s) to 0.6 rad at 1.5 s, -0.4 rad at 3 s, then held: cubics.
POINTS = [TrajectoryPoint(1.5, 0.6, 0.0), TrajectoryPoint(3.0, -0.4, 0.0)]


def message(points, joint='pm_joint') -> JointTrajectory:
    msg = JointTrajectory(joint_names=[joint])
    for p in points:
        msg.points.append(JointTrajectoryPoint(
            positions=[p.position], velocities=[] if p.velocity is None else [p.velocity],
            time_from_start=Duration(sec=int(p.time), nanosec=int(p.time % 1 * 1e9))))
    return msg


class Run:
    """Controller, a sender and a monitor; the plant joins once the trajectory is in."""

    def __init__(self, context) -> None:
        self.controller = ControllerNode(context=context, parameter_overrides=[
            Parameter('use_sim_time', value=True)])
        self.sender = Node('sender', context=context)
        self.publisher = self.sender.create_publisher(JointTrajectory,
                                                      'controller/joint_trajectory', 10)
        self.monitor = SilMonitor(lockstep=True, context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.nodes = [self.controller, self.sender, self.monitor]
        for node in self.nodes:
            self.executor.add_node(node)

    def send(self, msg: JointTrajectory) -> None:
        assert spin_until(self.executor, lambda: self.publisher.get_subscription_count() == 1)
        self.publisher.publish(msg)

    def start_plant(self) -> None:
        plant = PlantNode(context=self.controller.context, parameter_overrides=[
            Parameter('time_mode', value='sim'), Parameter('start_subscribers', value=2)])
        self.nodes.append(plant)
        self.executor.add_node(plant)

    def close(self) -> None:
        shut_down(self.executor, self.nodes)


def test_the_reference_follows_the_trajectory_and_the_joint_tracks_it(domain_id):
    with ros_context(domain_id, CASE1) as context:
        run = Run(context)
        try:
            run.send(message(POINTS))
            assert spin_until(run.executor, lambda: run.controller.counters['trajectories'] == 1)
            run.start_plant()
            assert spin_until(run.executor, lambda: run.monitor.samples.instants() >= 6000, 120)
        finally:
            run.close()
    trace = run.monitor.samples.trace()
    expected = TrajectoryReference(POINTS, 0.0, Sine(1.0, 1.0, 0.0, 0.0))
    positions = np.array([expected.sample(t).position for t in trace['t']])
    assert np.max(np.abs(trace['theta_d'] - positions)) <= 1e-12       # what reference showed
    assert trace['theta_d'][-1] == -0.4                                 # the last point, held
    assert rms_between(trace, 4.0, 6.0) <= 2e-3                         # default law, dead-zone


@pytest.mark.parametrize('points, joint, why', [
    (POINTS, 'elbow', "no joint 'pm_joint'"),
    (POINTS[::-1], 'pm_joint', 'point 1: time_from_start 1.5 s is not after'),
    ([TrajectoryPoint(1.0, math.nan, 0.0)], 'pm_joint', 'point 0 is not finite'),
    ([], 'pm_joint', 'no points'),
])
def test_a_bad_trajectory_is_refused_in_one_line_counted_and_the_reference_stays(
        domain_id, points, joint, why, capfd):
    with ros_context(domain_id, CASE1) as context:
        run = Run(context)
        try:
            before = run.controller.reference
            run.send(message(points, joint))
            assert spin_until(run.executor,
                              lambda: run.controller.counters['refused_trajectories'] == 1)
            assert run.controller.reference is before
            assert run.controller.counters['trajectories'] == 0
        finally:
            run.close()
    refusals = [line for line in capfd.readouterr().err.splitlines() if 'refused' in line]
    assert len(refusals) == 1 and why in refusals[0]
