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

"""A trajectory reference interpolates as joint_trajectory_controller does; holds its end."""
import math

import pytest

from pm_joint_ros.core.reference import ReferenceSample, Sine
from pm_joint_ros.core.trajectory import TrajectoryError, TrajectoryPoint, TrajectoryReference

SINE = Sine(amplitude=1.0, frequency=1.0, offset=0.0, phase=0.0)
P = TrajectoryPoint


def test_positions_only_give_straight_segments_from_the_reference_in_effect():
    ref = TrajectoryReference([P(1.0, 0.5), P(3.0, -0.5)], start=2.0, previous=SINE)
    start = math.sin(2.0)
    assert ref.sample(2.5).position == pytest.approx(start + 0.5 * (0.5 - start))
    assert ref.sample(2.5).velocity == pytest.approx(0.5 - start)
    assert ref.sample(4.0) == pytest.approx((0.0, -0.5, 0.0))          # halfway, slope -0.5


def test_with_velocities_each_segment_is_a_cubic_through_both_points():
    ref = TrajectoryReference([P(1.0, 0.5, 0.2), P(2.0, 0.0, -0.1)], start=0.0, previous=SINE)
    assert ref.sample(0.0)[:2] == pytest.approx((0.0, 1.0))             # sin, cos at 0
    assert ref.sample(1.0 - 1e-12)[:2] == pytest.approx((0.5, 0.2))
    assert ref.sample(2.0 - 1e-12)[:2] == pytest.approx((0.0, -0.1))


def test_with_accelerations_each_segment_is_a_quintic_matching_all_three():
    ref = TrajectoryReference([P(0.5, 0.3, 0.1, -2.0)], start=1.0, previous=SINE)
    begin = ReferenceSample(math.sin(1.0), math.cos(1.0), -math.sin(1.0))
    assert ref.sample(1.0) == pytest.approx(begin)
    assert ref.sample(1.5 - 1e-12) == pytest.approx((0.3, 0.1, -2.0), abs=1e-9)


def test_before_its_start_the_previous_reference_and_after_its_end_the_last_point_at_rest():
    ref = TrajectoryReference([P(1.0, 0.5, 0.2)], start=2.0, previous=SINE)
    assert ref.sample(1.0) == SINE.sample(1.0)
    assert ref.sample(3.0) == ref.sample(100.0) == (0.5, 0.0, 0.0)


def test_a_first_point_at_time_0_is_a_jump_to_it():
    ref = TrajectoryReference([P(0.0, 0.7), P(1.0, 0.9)], start=0.0, previous=SINE)
    assert ref.sample(0.0).position == pytest.approx(0.7)
    assert ref.sample(0.5).position == pytest.approx(0.8)


@pytest.mark.parametrize('points, words', [
    ([], 'no points'),
    ([P(1.0, 0.0), P(1.0, 0.1)], 'point 1: time_from_start 1 s is not after'),
    ([P(2.0, 0.0), P(1.0, 0.1)], 'is not after the previous point (2 s)'),
    ([P(1.0, math.nan)], 'point 0 is not finite'),
    ([P(-1.0, 0.0)], 'point 0: time_from_start -1 s is negative'),
    ([P(1.0, 0.0, 0.1), P(2.0, 0.0)], 'point 1 gives other derivatives than point 0'),
    ([P(1.0, 0.0, None, 0.1)], 'accelerations without velocities'),
])
def test_a_bad_trajectory_is_refused_with_the_reason(points, words):
    with pytest.raises(TrajectoryError) as err:
        TrajectoryReference(points, start=0.0, previous=SINE)
    assert words in str(err.value) and '\n' not in str(err.value)
