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

"""Bad input and faults: nothing crashes, nothing non-finite reaches the valve, all is said."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from pm_joint_ros.ros.controller import ControllerNode
from pm_joint_ros.core.control_law import ControlLaw
from pm_joint_ros.core.reference import ReferenceSample
from pm_joint_ros.core.safeguard import SafeguardedController
from pm_joint_ros.ros.interface import VOLTAGE_COMMAND, control_qos, joint_state
from pm_joint_ros.ros.plant import PlantNode
from pm_joint_ros.ros.spinning import shut_down, spin_until

from ros_harness import counters_of, ros_context
from scenario_runs import CONFIG

CASE1 = CONFIG / 'case1_deadzone.yaml'
PHYSICAL = CONFIG / 'physical.yaml'


class Probe:
    """A test node's view of one plant or controller: what it published, and a way to talk."""

    def __init__(self, node, context):
        self.node = node
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(node)
        self.states, self.outputs, self.commands, self.diagnostics = [], [], [], []
        node.create_subscription(JointState, 'joint_states', self.states.append, 1000)
        node.create_subscription(Float64, 'actuator_output', self.outputs.append, 1000)
        node.create_subscription(Float64, 'voltage_command', self.commands.append, 1000)
        node.create_subscription(DiagnosticArray, 'diagnostics', self.diagnostics.append, 100)
        self.command_pub = node.create_publisher(Float64, 'voltage_command', 10)
        self.state_pub = node.create_publisher(JointState, 'joint_states', 10)

    def counter(self, key):
        return counters_of(self.diagnostics[-1])[key] if self.diagnostics else 0

    def spin_until(self, condition, timeout=30.0):
        return spin_until(self.executor, condition, timeout)

    def close(self):
        shut_down(self.executor, [self.node])


def plant_probe(context, *overrides):
    return Probe(PlantNode(context=context, parameter_overrides=[
        Parameter('initial_position', value=0.0), Parameter('disturbance_amplitude', value=0.0),
        *overrides]), context)


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_a_non_finite_command_is_refused_and_0_V_applied(domain_id, bad):
    with ros_context(domain_id, CASE1) as context:
        probe = plant_probe(context)
        try:
            def send():
                probe.command_pub.publish(Float64(data=bad))
                return len(probe.outputs) >= 5 and probe.counter('refused_commands') >= 5
            assert probe.spin_until(send)
            assert all(o.data == 0.0 for o in probe.outputs)
            assert probe.states[-1].position[0] == 0.0          # at rest, 0 V: no motion
            assert probe.node.counters['refused_commands'] >= 5
        finally:
            probe.close()


def test_a_command_beyond_the_input_limit_is_clipped_and_counted(domain_id):
    with ros_context(domain_id, CASE1) as context:
        probe = plant_probe(context, Parameter('input_limit', value=10.0))
        try:
            def send():
                probe.command_pub.publish(Float64(data=50.0))
                return len(probe.outputs) >= 3
            assert probe.spin_until(send)
            assert probe.outputs[-1].data == pytest.approx(6.0)    # sat to 10 V, then 10 - b2
            assert probe.node.counters['clipped_commands'] >= 3
        finally:
            probe.close()


def test_without_commands_for_the_timeout_the_plant_applies_0_V_and_resumes(domain_id):
    with ros_context(domain_id, CASE1) as context:
        probe = plant_probe(context, Parameter('command_timeout', value=0.2))
        try:
            def send(n):
                def condition():
                    probe.command_pub.publish(Float64(data=5.0))
                    return len(probe.outputs) >= n
                return condition
            assert probe.spin_until(send(5))
            assert probe.states[-1].effort[0] == pytest.approx(2.0)    # b0 V = 2 * (5 - 4)
            assert probe.spin_until(lambda: probe.counter('command_timeouts') == 1)
            assert probe.diagnostics[-1].status[0].message == 'no voltage_command: applying 0 V'
            assert probe.spin_until(lambda: probe.states[-1].effort[0] == 0.0)
            assert probe.spin_until(send(len(probe.outputs) + 5))
            assert probe.spin_until(lambda: probe.states[-1].effort[0] == pytest.approx(2.0))
            assert not probe.node.timed_out and probe.node.counters['command_timeouts'] == 1
        finally:
            probe.close()


def controller_probe(context, *overrides):
    return Probe(ControllerNode(context=context, parameter_overrides=list(overrides)), context)


def test_joint_states_without_the_joint_mismatched_or_non_finite_are_ignored(domain_id):
    bad = [JointState(name=['elbow'], position=[0.1], velocity=[0.0]),
           JointState(name=['pm_joint'], position=[0.1], velocity=[]),
           JointState(name=['pm_joint'], position=[math.nan], velocity=[0.0])]
    with ros_context(domain_id, CASE1) as context:
        probe = controller_probe(context)
        try:
            def send():
                for msg in bad:
                    probe.state_pub.publish(msg)
                return probe.node.counters['ignored_states'] >= 30
            assert probe.spin_until(send)
            assert probe.commands == [] and probe.node.latest is None
        finally:
            probe.close()


def test_a_state_without_velocity_is_refused_in_one_line_unless_the_controller_observes(
        domain_id, capfd):
    no_velocity = JointState(name=['pm_joint'], position=[0.1], velocity=[])
    for source in ('measured', 'observer'):
        with ros_context(domain_id, CASE1) as context:
            probe = controller_probe(context, Parameter('velocity_source', value=source))
            try:
                def send():
                    no_velocity.header.stamp = probe.node.get_clock().now().to_msg()
                    probe.state_pub.publish(no_velocity)
                    return probe.node.counters['ignored_states'] >= 5 or len(probe.commands) >= 5
                assert probe.spin_until(send)
                ignored, commanded = probe.node.counters['ignored_states'], len(probe.commands)
            finally:
                probe.close()
        assert (ignored > 0, commanded > 0) == (source == 'measured', source == 'observer')
    refusals = [line for line in capfd.readouterr().err.splitlines() if 'ignored' in line]
    assert refusals and all("no velocity, and velocity_source is 'measured'" in line
                            for line in refusals)


def test_without_valid_state_the_controller_publishes_0_V_once_and_resumes(domain_id):
    with ros_context(domain_id, CASE1) as context:
        probe = controller_probe(context, Parameter('state_timeout', value=0.2))
        try:
            def send(enough):
                """Publish a fresh state: the controller serves each stamp once."""
                probe.state_pub.publish(joint_state(probe.node.get_clock().now().to_msg(),
                                                    0.5, 0.0, 0.0))
                return len(probe.commands) >= enough
            assert probe.spin_until(lambda: send(20))
            assert probe.spin_until(lambda: probe.node.counters['state_timeouts'] == 1)
            assert probe.spin_until(lambda: probe.commands[-1].data == 0.0)
            silent = len(probe.commands)
            assert probe.spin_until(lambda: probe.counter('state_timeouts') == 1)
            assert len(probe.commands) == silent                  # 0 V once, then nothing
            assert probe.spin_until(lambda: send(silent + 5))
            assert not probe.node.stale and probe.commands[-1].data != 0.0
        finally:
            probe.close()


def test_the_safeguard_resets_non_finite_weights_and_uses_pd_for_that_step():
    law = ControlLaw()
    law.v_a[3] = math.nan
    guard = SafeguardedController(law)
    ref = ReferenceSample(0.3, 0.1, -0.4)
    out = guard.step(0.5, -0.2, ref, 1e-3)
    assert out.u == pytest.approx(-11.0)            # pd: -Y_d - K_r r = 2.0 - 13.0
    assert guard.numeric_resets == 1 and np.all(law.v_a == -0.1)
    assert math.isfinite(guard.step(0.5, -0.2, ref, 1e-3).u) and guard.numeric_resets == 1


def test_the_controller_node_never_publishes_a_non_finite_command(domain_id):
    with ros_context(domain_id, CASE1) as context:
        plant = PlantNode(context=context, parameter_overrides=[
            Parameter('time_mode', value='sim')])
        probe = controller_probe(context, Parameter('use_sim_time', value=True))
        probe.executor.add_node(plant)
        try:
            assert probe.spin_until(lambda: len(probe.commands) >= 100)
            probe.node.adaptive.w_b[0, 0] = math.inf           # a numeric blow-up, injected
            assert probe.spin_until(lambda: len(probe.commands) >= 200)
            assert all(math.isfinite(c.data) for c in probe.commands)
            assert probe.node.counters['numeric_resets'] == 1
            assert probe.node.adaptive.weights_finite()
        finally:
            probe.close()
            plant.destroy_node()


def same_adaptive_state(a, b) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(a, b))


def test_the_weights_stay_as_they_are_while_the_plant_does_not_hear_the_controller(domain_id):
    rate = [Parameter('control_rate', value=500.0)]
    with ros_context(domain_id, PHYSICAL) as context:
        plant = PlantNode(context=context, parameter_overrides=[
            *rate, Parameter('publish_rate', value=500.0)])
        controller = ControllerNode(context=context, parameter_overrides=rate)
        executor = SingleThreadedExecutor(context=context)
        for node in (plant, controller):
            executor.add_node(node)
        law = controller.adaptive

        def serves(seconds):
            """Spin until the controller has served ``seconds`` more of states."""
            since = controller.served_ns
            return spin_until(executor, lambda: controller.served_ns > since + seconds * 1e9)
        try:
            assert serves(1.0) and controller.adapting
            command = next(sub for sub in plant.subscriptions
                           if sub.topic_name == f'/{VOLTAGE_COMMAND}')
            plant.destroy_subscription(command)         # the plant hears the controller no more
            assert spin_until(executor, lambda: not controller.adapting)
            held, holds = law.snapshot(), controller.counters['adaptation_holds']
            assert serves(2.0)                          # commanding a joint at 0 V, 2 s
            assert plant.timed_out and same_adaptive_state(law.snapshot(), held)
            plant.create_subscription(Float64, VOLTAGE_COMMAND, plant.on_command,
                                      control_qos(lockstep=False))
            assert spin_until(executor, lambda: controller.adapting)
            assert serves(0.2) and not same_adaptive_state(law.snapshot(), held)
            assert controller.counters['adaptation_holds'] == holds
        finally:
            shut_down(executor, [plant, controller])


def run(args, domain_id):
    return subprocess.run([sys.executable, '-m', *args], capture_output=True, text=True,
                          timeout=60, env={**os.environ, 'ROS_DOMAIN_ID': str(domain_id)})


@pytest.mark.parametrize('module, text, words', [
    ('plant', None, ['cannot read the scenario file']),
    ('controller', None, ['cannot read the scenario file']),
    ('plant', 'plant: {ros__parameters: {b0: 2.0}\n', ['malformed YAML', 'line 2']),
    ('controller', 'controller:\n  ros__parameters: [\n', ['malformed YAML']),
    ('plant', 'plant:\n  ros__parameters:\n    deadzone_lower: 1.0\n',
     ["parameter 'deadzone_lower' = 1.0", '[-1000, 0]']),
    ('controller', 'controller:\n  ros__parameters:\n    gain_k: 1.0\n',
     ["unknown parameter 'gain_k'"]),
])
def test_a_bad_scenario_file_ends_a_node_with_one_line_naming_it(tmp_path, domain_id, module,
                                                                 text, words):
    path = tmp_path / 'scenario.yaml'
    if text is not None:
        path.write_text(text)
    done = run([f'pm_joint_ros.{module}', '--ros-args', '--params-file', str(path)], domain_id)
    assert done.returncode == 2
    line = done.stderr.strip()
    assert '\n' not in line and 'Traceback' not in line
    assert line.startswith(f'{module}: ') and str(path) in line
    for word in words:
        assert word in line
