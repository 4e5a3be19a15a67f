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

"""A real actuator and sensor: the valve's range known to every law, an encoder, no velocimeter.

Bars at 1 kHz over 20 s, steady state t >= 5 s, on the true angle (docs/actuator_sensor.md).
"""
import math

import numpy as np
import pytest

from pm_joint_ros import study
from pm_joint_ros.core.control_law import ControlLaw, Gains, LawLimits
from pm_joint_ros.core.observer import MissingVelocity, ObserverSettings, StateEstimatingController
from pm_joint_ros.core.reference import ReferenceSample
from pm_joint_ros.core.sensor import Sensor, SensorModel

from scenario_runs import run_cache

COUNT = 2 * math.pi / 65536            # a 16-bit encoder
VALVE = ('case1_valve', 'case2_valve', 'physical')


@pytest.fixture(scope='module')
def runs(scenarios):
    return run_cache(scenarios, 20.0)


def test_the_exact_sensor_passes_the_true_state_bit_for_bit():
    assert Sensor().measure(0.1234567890123, -4.5) == (0.1234567890123, -4.5)


def test_an_encoder_rounds_the_angle_to_a_whole_count():
    angle = Sensor(SensorModel(position_resolution=COUNT)).measure(0.3, 1.0).position
    assert angle / COUNT == round(angle / COUNT) and abs(angle - 0.3) <= COUNT / 2


def test_a_delay_of_2_publishes_the_angle_of_2_periods_ago_the_first_repeated_before():
    sensor = Sensor(SensorModel(measurement_delay=2))
    assert [sensor.measure(y, 0.0).position for y in (1.0, 2.0, 3.0, 4.0)] == [1.0, 1.0, 1.0, 2.0]


def test_without_a_velocity_sensor_the_measurement_has_no_velocity():
    assert Sensor(SensorModel(velocity_measured=False)).measure(0.2, 3.0) == (0.2, None)


def test_the_angle_noise_is_seeded():
    first, again = (Sensor(SensorModel(position_noise=1e-3, seed=4)) for _ in range(2))
    values = [first.measure(0.0, 0.0).position for _ in range(5)]
    assert values == [again.measure(0.0, 0.0).position for _ in range(5)]
    assert len(set(values)) == 5


def test_a_law_told_measured_refuses_a_state_without_velocity():
    controller = StateEstimatingController(ControlLaw())
    with pytest.raises(MissingVelocity, match="no velocity and velocity_source is 'measured'"):
        controller.step(0.1, None, ReferenceSample(0.0, 0.0, 0.0), 1e-3)
    observed = StateEstimatingController(ControlLaw(),
                                         ObserverSettings(velocity_source='observer'))
    assert math.isfinite(observed.step(0.1, None, ReferenceSample(0.0, 0.0, 0.0), 1e-3).u)


def test_one_reset_puts_back_the_weights_zeta_the_inverse_and_both_observers(scenarios):
    scenario = scenarios['case1_encoder']
    values = {'observer_inverse_from_intended': True}
    used = study.controller_for(scenario, 'adaptive_inverse:inverse_observer', values)
    fresh = study.controller_for(scenario, 'adaptive_inverse:inverse_observer', values)
    for k in range(200):
        used.step(0.01 * k, None, ReferenceSample(0.0, 0.0, 0.0), 1e-3)
    assert used.law.zeta > 0.0 and used.observer.started and used.intended.started
    used.reset()
    law, start = used.law, fresh.law
    assert law.zeta == 0.0 and np.array_equal(law.v_a, start.v_a)
    assert np.array_equal(law.deadzone_inverse.phi, start.deadzone_inverse.phi)
    for observer in (used.observer, used.intended):
        assert not observer.started and not observer.z.any()


def test_a_clipped_command_scales_every_gradient_by_the_part_the_valve_passes():
    gains = Gains(leak_va=0.0, leak_zeta=0.0)
    ref = ReferenceSample(0.0, 0.0, 0.0)
    free = ControlLaw(gains=gains)
    limited = ControlLaw(gains=gains, limits=LawLimits(command_limit=12.0))
    out_free, out = free.step(1.0, 0.0, ref, 1e-3), limited.step(1.0, 0.0, ref, 1e-3)
    assert abs(out_free.u) > 12.0 and out.u == math.copysign(12.0, out_free.u)
    assert out.sigma == pytest.approx(12.0 / abs(out_free.u))
    assert limited.zeta == pytest.approx(out.sigma * free.zeta)                         # (23)
    v_a0 = np.full(12, -0.1)
    assert limited.v_a - v_a0 == pytest.approx(out.sigma * (free.v_a - v_a0))           # (14)


@pytest.mark.parametrize('name', VALVE + ('physical_encoder',))
def test_no_controller_of_the_study_commands_beyond_the_12_V_the_controller_knows(
        scenarios, name):
    for controller in study.CONTROLLERS:
        result = study.run(scenarios[name], controller, 2.0)
        assert np.max(np.abs(result.trace['u'])) <= 12.0, controller


@pytest.mark.parametrize('name', ['case1_valve', 'case2_valve'])
def test_behind_a_12_V_valve_adaptive_inverse_tracks_within_1e_4_rad_at_5_V_per_s(runs, name):
    metrics = runs(name, study.FILE).metrics
    assert metrics['max_u'] <= 12.0
    assert metrics['rms_e1_ss'] <= 1e-4 and metrics['tv_u_ss'] <= 5.0


@pytest.mark.parametrize('name, controller', [('physical', 'adaptive_inverse:inverse_valve'),
                                              ('physical_inverse', study.FILE)])
def test_on_the_physical_joint_adaptive_inverse_tracks_within_2e_4_rad_at_5_V_per_s(
        runs, name, controller):
    metrics = runs(name, controller).metrics
    assert metrics['max_u'] <= 12.0
    assert metrics['rms_e1_ss'] <= 2e-4 and metrics['tv_u_ss'] <= 5.0


@pytest.mark.parametrize('name', VALVE)
def test_behind_a_12_V_valve_the_default_law_is_smooth_within_10_V_per_s(runs, name):
    assert runs(name, 'adaptive_nn:default').metrics['tv_u_ss'] <= 10.0


@pytest.mark.parametrize('name, bar', [('case1_encoder', 5e-4), ('case2_encoder', 3e-4)])
def test_on_a_16_bit_encoder_one_period_late_without_velocity_adaptive_inverse_tracks(
        runs, name, bar):
    metrics = runs(name, study.FILE).metrics
    assert metrics['rms_e1_ss'] <= bar and metrics['tv_u_ss'] <= 20.0


def test_the_realistic_joint_tracks_within_1e_3_rad_within_the_valve(runs):
    metrics = runs('physical_encoder', study.FILE).metrics
    assert metrics['max_u'] <= 12.0 and metrics['rms_e1_ss'] <= 1e-3


def test_the_realistic_joint_varies_its_command_by_at_most_20_V_per_s(runs):
    assert runs('physical_encoder', study.FILE).metrics['tv_u_ss'] <= 20.0
