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

"""The actuator: input limit, then the nonsymmetric dead-zone D(u) of Sec. II-A."""
import math

import pytest

from pm_joint_ros.core.deadzone import Actuator, DeadZone

PAPER = DeadZone(lower=-3.0, upper=4.0)


@pytest.mark.parametrize('u', [-2.999, -1.0, 0.0, 2.0, 3.999])
def test_inside_the_band_the_output_is_zero(u):
    assert PAPER.output(u) == 0.0


@pytest.mark.parametrize('u', [-3.0, 4.0])
def test_at_both_edges_the_output_is_zero(u):
    assert PAPER.output(u) == 0.0


def test_below_the_band_the_output_is_m1_u_minus_b1():
    assert PAPER.output(-5.0) == pytest.approx(-2.0)     # m1(u) = u - b1 = -5 + 3


def test_above_the_band_the_output_is_m2_u_minus_b2():
    assert PAPER.output(10.0) == pytest.approx(6.0)      # m2(u) = u - b2 = 10 - 4


def test_slopes_scale_each_branch_separately():
    dz = DeadZone(lower=-1.0, upper=2.0, slope_lower=0.5, slope_upper=1.5)
    assert dz.output(-3.0) == pytest.approx(-1.0)        # 0.5 (-3 + 1)
    assert dz.output(4.0) == pytest.approx(3.0)          # 1.5 (4 - 2)


def test_without_dead_zone_the_output_is_the_input():
    assert DeadZone().output(-2.5) == -2.5
    assert DeadZone().output(7.0) == 7.0


def test_inverse_undoes_the_dead_zone_on_both_branches():
    dz = DeadZone(lower=-2.0, upper=3.0, slope_lower=0.7, slope_upper=1.3)
    for v in (-4.0, -0.01, 0.01, 5.0):
        assert dz.output(dz.inverse(v)) == pytest.approx(v)
    assert dz.inverse(0.0) == 0.0


@pytest.mark.parametrize('kwargs', [dict(lower=0.5), dict(upper=-0.5), dict(slope_lower=0.0),
                                    dict(slope_upper=-1.0), dict(lower=math.nan)])
def test_invalid_bounds_or_slopes_are_refused(kwargs):
    with pytest.raises(ValueError):
        DeadZone(**kwargs)


def test_input_limit_saturates_before_the_dead_zone():
    actuator = Actuator(PAPER, limit=10.0)
    assert actuator.output(250.0) == pytest.approx(6.0)   # sat to 10, then 10 - 4
    assert actuator.output(-250.0) == pytest.approx(-7.0)  # sat to -10, then -10 + 3
    assert actuator.output(8.0) == pytest.approx(4.0)      # inside the limit: untouched


@pytest.mark.parametrize('limit', [0.0, math.inf])
def test_a_zero_or_infinite_limit_means_none(limit):
    assert Actuator(PAPER, limit=limit).output(500.0) == pytest.approx(496.0)


def test_a_negative_limit_is_refused():
    with pytest.raises(ValueError):
        Actuator(PAPER, limit=-1.0)
