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

"""The plant of Sec. II: the physical PM pair agrees with its normalized linearization."""
import math

import pytest

from pm_joint_ros.core.model import (Disturbance, MusclePair, NormalizedPlant, PhysicalPlant,
                                     advance, rk4_step, substeps)
from pm_joint_ros.core.parameters import build_muscles

from scenario_runs import scenario

NO_DISTURBANCE = Disturbance(amplitude=0.0)


def physical_and_linear():
    muscles = build_muscles(scenario('physical').plant)
    b0, d1, d2 = muscles.linearized()
    return (PhysicalPlant(muscles, NO_DISTURBANCE), NormalizedPlant(b0, d1, d2, NO_DISTURBANCE))


def test_linearized_constants_follow_spec_formulas():
    m = MusclePair(k0=2.0, u0=3.0, kv=0.5, kf1=0.2, kf2=-0.3, kf3=0.4, kf4=1.0, eps0=0.1,
                   l0=0.5, radius=0.1, inertia=0.25, damping=0.05)
    b0, d1, d2 = m.linearized()
    f0 = 0.2 * 0.01 - 0.3 * 0.1 + 0.4                       # kf1 eps0^2 + kf2 eps0 + kf3 = 0.372
    assert b0 == pytest.approx(2 * 2.0 * 0.5 * 0.1 * f0 / 0.25)            # 0.2976
    assert d1 == pytest.approx(2 * 2.0 * 3.0 * 0.01 * (2 * 0.2 * 0.1 - 0.3) / (0.5 * 0.25))
    assert d2 == pytest.approx(-0.05 / 0.25)


def test_the_physical_scenario_linearizes_to_the_constants_the_design_states():
    """docs/design.md §1.2: b0 = 1.978, d1 = -2.058, d2 = -0.643, to the doc's three decimals."""
    b0, d1, d2 = build_muscles(scenario('physical').plant).linearized()
    assert (b0, d1, d2) == pytest.approx((1.978, -2.058, -0.643), abs=5e-4)


@pytest.mark.parametrize('theta, omega, v', [(1e-3, 0.01, 0.5), (-1e-3, -0.02, -0.8),
                                             (5e-4, 0.0, 0.0)])
def test_physical_and_normalized_derivatives_agree_for_small_angles(theta, omega, v):
    physical, linear = physical_and_linear()
    # they differ only by the 2 k0 kv R kf1 (R theta / l0)^2 V / Ic term, ~1e-9 here
    assert physical.acceleration(theta, omega, v, 0.0) == pytest.approx(
        linear.acceleration(theta, omega, v, 0.0), abs=1e-8)


def test_the_small_angle_mismatch_is_second_order_in_theta():
    physical, linear = physical_and_linear()
    gap = [abs(physical.acceleration(th, 0.0, 1.0, 0.0) - linear.acceleration(th, 0.0, 1.0, 0.0))
           for th in (1e-2, 2e-2)]
    assert gap[1] / gap[0] == pytest.approx(4.0, rel=1e-3)


def test_physical_and_normalized_states_agree_over_one_second_of_small_motion():
    physical, linear = physical_and_linear()
    state_p = state_l = (1e-3, 0.0)
    for k in range(1000):
        v = 0.01 * math.sin(0.01 * k)        # small input: the joint stays within a few mrad
        state_p = advance(physical, state_p, v, k * 1e-3, 1e-3, 1e-3)
        state_l = advance(linear, state_l, v, k * 1e-3, 1e-3, 1e-3)
    assert abs(state_p[0]) < 0.01
    assert state_p == pytest.approx(state_l, abs=1e-9)


def test_a_negative_pressure_is_clamped_to_zero():
    physical, _ = physical_and_linear()
    m = physical.muscles
    limit = m.u0 / m.kv                       # P_b2 = k0 u0 - k0 kv V reaches 0 here
    assert not physical.pressure_clamped(0.99 * limit)
    assert physical.pressure_clamped(1.01 * limit)
    # beyond the limit only muscle 1 pulls: the torque grows at half the linear rate
    slope_inside = physical.acceleration(0, 0, 0.5 * limit, 0) / (0.5 * limit)
    extra = physical.acceleration(0, 0, 2 * limit, 0) - physical.acceleration(0, 0, limit, 0)
    assert extra / limit == pytest.approx(slope_inside / 2, rel=1e-9)


def test_disturbance_is_a_sin_of_state_times_cos_of_time():
    d = Disturbance(amplitude=0.2, frequency=1.0)
    assert d(0.3, 0.2, 2.0) == pytest.approx(0.2 * math.sin(0.5) * math.cos(2.0))


def test_rk4_integrates_a_harmonic_oscillator_to_fourth_order():
    spring = NormalizedPlant(b0=1.0, d1=-1.0, d2=0.0, disturbance=NO_DISTURBANCE)
    y = (1.0, 0.0)
    for k in range(1000):
        y = rk4_step(spring, *y, 0.0, k * 1e-2, 1e-2)
    assert y[0] == pytest.approx(math.cos(10.0), abs=1e-9)
    assert y[1] == pytest.approx(-math.sin(10.0), abs=1e-9)


def test_the_hold_period_is_split_into_steps_no_longer_than_the_maximum():
    assert substeps(1e-3, 1e-3) == 1
    assert substeps(2e-3, 1e-3) == 2
    assert substeps(1e-3, 3e-4) == 4
