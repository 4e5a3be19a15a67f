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

"""The plant and controller nodes: parameters, run-time changes, reset, commands by hand."""
import contextlib
import subprocess
import sys

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger

from pm_joint_ros.core.parameter_fields import parameters_markdown
from pm_joint_ros.ros.controller import ControllerNode
from pm_joint_ros.core.parameters import CONTROLLER_PARAMETERS, PLANT_PARAMETERS
from pm_joint_ros.ros.interface import (CONTROLLER_STATE_LABELS, STREAM_QOS, joint_state,
                                        nanoseconds_of, stamp_of)
from pm_joint_ros.ros.parameter_list import NODE_PARAMETER_CLASSES
from pm_joint_ros.ros.plant import PlantNode
from pm_joint_ros.ros.spinning import shut_down, spin_until

from ros_harness import ros_context
from scenario_runs import CONFIG, scenario

CASE1 = CONFIG / 'case1_deadzone.yaml'


def test_a_scenario_file_round_trips_into_the_nodes(domain_id):
    expected = scenario('physical')
    with ros_context(domain_id, CONFIG / 'physical.yaml') as context:
        plant, controller = PlantNode(context=context), ControllerNode(context=context)
        try:
            for node, specs, values in ((plant, PLANT_PARAMETERS, expected.plant),
                                        (controller, CONTROLLER_PARAMETERS, expected.controller)):
                for spec in specs:
                    value = node.get_parameter(spec.name).value
                    value = list(value) if isinstance(spec.default, list) else value
                    assert value == values[spec.name], spec.name
            assert plant.setup.actuator.limit == 12.0
            assert type(plant.setup.plant).__name__ == 'PhysicalPlant'
        finally:
            plant.destroy_node()
            controller.destroy_node()


def test_every_parameter_is_declared_with_description_and_range(domain_id):
    with ros_context(domain_id, CASE1) as context:
        node = ControllerNode(context=context)
        try:
            k, = node.describe_parameters(['k'])
            assert 'r = k e1 + e2' in k.description
            assert (k.floating_point_range[0].from_value, k.floating_point_range[0].to_value) \
                == (1e-3, 1e3)
            seed, = node.describe_parameters(['seed'])
            assert seed.read_only and seed.integer_range[0].to_value == 2**31 - 1
        finally:
            node.destroy_node()


def run_node(module, tmp_path, text, domain_id):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    return subprocess.run([sys.executable, '-m', f'pm_joint_ros.{module}', '--ros-args',
                           '--params-file', str(path)], capture_output=True, text=True,
                          timeout=60, env={**__import__('os').environ,
                                           'ROS_DOMAIN_ID': str(domain_id)})


@pytest.mark.parametrize('module, text, words', [
    ('controller', 'controller:\n  ros__parameters:\n    k: -1.0\n',
     ["'k'", '-1.0', 'out of range', '[0.001, 1000]']),
    ('controller', "controller:\n  ros__parameters:\n    k: 'fast'\n",
     ["'k'", 'wrong type', 'float']),
    ('plant', 'plant:\n  ros__parameters:\n    deadzone_lower: 2.0\n',
     ["'deadzone_lower'", '[-1000, 0]']),
    ('plant', 'plant:\n  ros__parameters:\n    modle: physical\n', ["unknown parameter 'modle'"]),
    ('plant', "plant:\n  ros__parameters:\n    model: hydraulic\n",
     ["'model'", 'normalized, physical']),
])
def test_a_bad_value_is_refused_at_start_up_in_one_line(tmp_path, domain_id, module, text,
                                                        words):
    done = run_node(module, tmp_path, text, domain_id)
    assert done.returncode == 2
    message = done.stderr.strip()
    assert '\n' not in message and 'Traceback' not in message
    for word in words:
        assert word in message


def test_set_parameters_refuses_bad_values_with_a_reason(domain_id):
    with ros_context(domain_id, CASE1) as context:
        node = ControllerNode(context=context)
        try:
            out_of_range, = node.set_parameters([Parameter('alpha', value=0.0)])
            assert not out_of_range.successful and 'alpha' in out_of_range.reason
            wrong_type, = node.set_parameters([Parameter('k', value='six')])
            assert not wrong_type.successful
            fixed, = node.set_parameters([Parameter('hidden_compensator', value=50)])
            assert not fixed.successful and 'read-only' in fixed.reason
            assert node.adaptive.gains.alpha == 0.1 and node.adaptive.w_b.shape == (5, 21)
        finally:
            node.destroy_node()


class Listener:
    """Collects controller_state messages as dicts."""

    def __init__(self, node):
        self.states = []
        node.create_subscription(Float64MultiArray, 'controller_state', self.on_state, 100)

    def on_state(self, msg):
        self.states.append({d.label: v for d, v in zip(msg.layout.dim, msg.data)})


@contextlib.contextmanager
def lockstep_pair(domain_id):
    """A plant and a controller in lockstep on one executor of a context of their own."""
    with ros_context(domain_id, CASE1) as context:
        plant = PlantNode(context=context,
                          parameter_overrides=[Parameter('time_mode', value='sim')])
        controller = ControllerNode(context=context,
                                    parameter_overrides=[Parameter('use_sim_time', value=True)])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(plant)
        executor.add_node(controller)
        try:
            yield plant, controller, executor
        finally:
            shut_down(executor, [plant, controller])


def test_a_changed_gain_is_in_effect_from_the_next_control_step(domain_id):
    with lockstep_pair(domain_id) as (plant, controller, executor):
        listener = Listener(controller)
        assert spin_until(executor, lambda: len(listener.states) >= 50)
        result, = controller.set_parameters([Parameter('k', value=6.0)])
        assert result.successful
        seen = len(listener.states)
        assert spin_until(executor, lambda: len(listener.states) >= seen + 3)
        before, after = listener.states[seen - 1], listener.states[seen]
        assert before['r'] == pytest.approx(8.0 * before['e1'] + before['e2'])
        assert after['r'] == pytest.approx(6.0 * after['e1'] + after['e2'])


def test_controller_state_is_labelled(domain_id):
    with lockstep_pair(domain_id) as (plant, controller, executor):
        msgs = []
        controller.create_subscription(Float64MultiArray, 'controller_state', msgs.append, 10)
        assert spin_until(executor, lambda: msgs)
        assert tuple(d.label for d in msgs[0].layout.dim) == CONTROLLER_STATE_LABELS
        assert len(msgs[0].data) == 11


def test_the_nodes_keep_qos_event_handlers_only_on_the_inputs_they_serve(domain_id):
    """2 handlers (incompatible QoS, incompatible type) on joint_states / voltage_command only."""
    with lockstep_pair(domain_id) as (plant, controller, executor):
        inputs = {plant: '/voltage_command', controller: '/joint_states'}
        for node, topic in inputs.items():
            served, = [s for s in node.subscriptions if s.topic_name == topic]
            assert len(served.event_handlers) == 2
            assert list(node.waitables) == served.event_handlers


@pytest.mark.parametrize('lockstep, reliability', [
    (True, ReliabilityPolicy.RELIABLE), (False, ReliabilityPolicy.BEST_EFFORT)])
def test_the_control_inputs_are_best_effort_on_a_wall_clock_and_reliable_in_lockstep(
        domain_id, lockstep, reliability):
    """A SIGKILLed reliable reader holds its writer for the DDS lease (docs/design.md §8)."""
    with ros_context(domain_id, CASE1) as context:
        plant = PlantNode(context=context, parameter_overrides=[
            Parameter('time_mode', value='sim' if lockstep else 'wall')])
        controller = ControllerNode(context=context, parameter_overrides=[
            Parameter('use_sim_time', value=lockstep)])
        try:
            for node, topic in ((plant, 'voltage_command'), (controller, 'joint_states')):
                info, = [i for i in node.get_subscriptions_info_by_topic(topic)
                         if i.node_name == node.get_name()]
                assert info.qos_profile.reliability == reliability
        finally:
            for node in (plant, controller):
                node.destroy_node()


def test_on_a_wall_clock_a_state_is_served_as_it_arrives_and_at_most_once_a_period(domain_id):
    """500 Hz: a state 2 ms after the last is served on arrival, one 1 ms after it at the tick.

    The controller is not spun: its callbacks are called in order, a listener counts what it
    publishes.
    """
    with ros_context(domain_id, CASE1) as context:
        controller = ControllerNode(context=context, parameter_overrides=[
            Parameter('control_rate', value=500.0)])
        listener = rclpy.create_node('listener', context=context)
        commands = []
        listener.create_subscription(Float64, 'voltage_command', commands.append, STREAM_QOS)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener)

        def arrives(us):
            controller.on_joint_states(joint_state(stamp_of(t0 + us * 1000), 1.0, 0.0, 0.0))

        def published(count):
            return spin_until(executor, lambda: len(commands) >= count) and \
                len(commands) == count
        try:
            assert spin_until(executor, lambda: controller.command_pub.get_subscription_count())
            t0 = controller.get_clock().now().nanoseconds
            arrives(0)
            assert controller.served_ns == t0 and published(1)          # before any tick
            arrives(1000)                                   # 1 ms: under 3/4 of the period
            controller.on_tick()                            # the period had its state
            assert controller.served_ns == t0
            controller.on_tick()                            # served at the next tick
            assert controller.served_ns == t0 + 1_000_000 and published(2)
            controller.on_tick()                            # a period with no new state: held
            assert published(3) and commands[2].data == commands[1].data
            arrives(3000)                                   # 2 ms after the last served
            assert controller.served_ns == t0 + 3_000_000 and published(4)
            arrives(4600)                                   # 1.6 ms on, but the same period
            controller.on_tick()
            assert controller.served_ns == t0 + 3_000_000
            controller.on_tick()
            assert controller.served_ns == t0 + 4_600_000 and published(5)
            assert not spin_until(executor, lambda: len(commands) > 5, timeout=0.5)
        finally:
            shut_down(executor, [listener])
            controller.destroy_node()


def test_a_listener_that_comes_mid_run_gets_reference_and_controller_state(domain_id):
    with lockstep_pair(domain_id) as (plant, controller, executor):
        assert spin_until(executor, lambda: plant.t_ns >= 50_000_000)    # 50 steps
        references, states = [], []
        controller.create_subscription(JointState, 'reference', references.append, 100)
        controller.create_subscription(Float64MultiArray, 'controller_state', states.append,
                                       100)
        assert spin_until(executor, lambda: len(references) >= 3 and len(states) >= 3)
        assert references[0].header.stamp.nanosec >= 50_000_000


def test_reset_service_puts_the_weights_back(domain_id):
    with lockstep_pair(domain_id) as (plant, controller, executor):
        client = controller.create_client(Trigger, '/controller/reset')
        assert spin_until(executor, lambda: controller.adaptive.zeta > 0.1)
        executor.remove_node(plant)          # no new state: the weights change only by reset
        assert client.wait_for_service(timeout_sec=10)
        future = client.call_async(Trigger.Request())
        assert spin_until(executor, future.done)
        assert future.result().success
        assert controller.counters["resets"] == 1 and (controller.adaptive.v_b == -0.1).all()


@pytest.mark.parametrize('command, moves', [(2.0, 0), (-2.9, 0), (5.0, 1), (-5.0, -1)])
def test_a_constant_command_by_hand_moves_the_joint_as_the_dead_zone_says(domain_id, command,
                                                                          moves):
    """At rest, without disturbance: inside the band [-3, 4] V the joint does not move."""
    with ros_context(domain_id, CASE1) as context:
        plant = PlantNode(context=context, parameter_overrides=[
            Parameter('initial_position', value=0.0),
            Parameter('disturbance_amplitude', value=0.0)])
        person = plant.create_publisher(Float64, 'voltage_command', 10)
        states = []
        plant.create_subscription(JointState, 'joint_states', states.append, 100)
        outputs = []
        plant.create_subscription(Float64, 'actuator_output', outputs.append, 100)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(plant)
        try:
            def publish_and_count():
                person.publish(Float64(data=command))
                return len(outputs) >= 20
            assert spin_until(executor, publish_and_count)
            assert outputs[-1].data == pytest.approx({2.0: 0.0, -2.9: 0.0, 5.0: 1.0,
                                                      -5.0: -2.0}[command])
            position = states[-1].position[0]
            if moves == 0:
                assert position == 0.0 and states[-1].velocity[0] == 0.0
            else:
                assert position * moves > 0.0
        finally:
            shut_down(executor, [plant])


def test_docs_parameters_md_lists_every_parameter_of_the_three_nodes_as_declared():
    assert (CONFIG.parent / 'docs' / 'parameters.md').read_text() == \
        parameters_markdown(NODE_PARAMETER_CLASSES)
    assert list(NODE_PARAMETER_CLASSES) == ['controller', 'plant', 'recorder']


@pytest.mark.parametrize('nanoseconds', [0, 1, 999_999_999, 1_500_000_000, 2 ** 40 + 7])
def test_stamps_are_those_of_rclpy_time(nanoseconds):
    assert stamp_of(nanoseconds) == Time(nanoseconds=nanoseconds).to_msg()
    assert nanoseconds_of(stamp_of(nanoseconds)) == nanoseconds


@pytest.mark.parametrize('command, parameter', [('plant', 'input_limit'),
                                                ('controller', 'feedback_gain'),
                                                ('record', 'output')])
def test_help_prints_the_parameters_and_starts_no_node(command, parameter, tmp_path):
    done = subprocess.run([sys.executable, '-m', f'pm_joint_ros.{command}', '--help'],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f'usage: ros2 run pm_joint_ros {command} [--ros-args ')
    assert f'\n  {parameter} = ' in done.stdout
    assert list(tmp_path.iterdir()) == []          # the recorder began no bag here
