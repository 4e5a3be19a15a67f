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

"""A reference that follows a joint trajectory, interpolated as joint_trajectory_controller does.

Between two points the segment is a polynomial in time that matches what both points give:
positions only, linear; positions and velocities, a cubic; with accelerations too, a quintic.
The first segment starts from the reference in effect when the trajectory starts (its position,
velocity and acceleration), so the switch is continuous as far as the interpolation allows;
after the last point the reference holds its position at rest.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence

from .reference import Reference, ReferenceSample


class TrajectoryError(ValueError):
    """A trajectory that is refused, with the reason in one line."""


@dataclass(frozen=True)
class TrajectoryPoint:
    """One point: time from the trajectory's start (s), position (rad), optional derivatives."""

    time: float
    position: float
    velocity: Optional[float] = None
    acceleration: Optional[float] = None


@dataclass(frozen=True)
class _Segment:
    start: float
    duration: float
    coefficients: Sequence[float]     # of (t - start)^0 .. ^5

    def sample(self, t: float) -> ReferenceSample:
        s = min(max(t - self.start, 0.0), self.duration)
        c = self.coefficients
        position = velocity = acceleration = 0.0
        for k in range(len(c) - 1, -1, -1):           # Horner, with the two derivatives
            acceleration = acceleration * s + 2.0 * velocity
            velocity = velocity * s + position
            position = position * s + c[k]
        return ReferenceSample(position, velocity, acceleration)


def _coefficients(a: ReferenceSample, b: TrajectoryPoint, duration: float,
                  order: str) -> List[float]:
    """The polynomial from state ``a`` to point ``b`` over ``duration``: linear, cubic, quintic."""
    p0, v0, a0 = a
    p1, d = b.position, duration
    if order == 'linear':
        return [p0, (p1 - p0) / d]
    if order == 'cubic':
        v1 = b.velocity
        return [p0, v0, (3 * (p1 - p0) - (2 * v0 + v1) * d) / d**2,
                (2 * (p0 - p1) + (v0 + v1) * d) / d**3]
    v1, a1 = b.velocity, b.acceleration
    return [p0, v0, a0 / 2,
            (20 * (p1 - p0) - (8 * v1 + 12 * v0) * d - (3 * a0 - a1) * d**2) / (2 * d**3),
            (30 * (p0 - p1) + (14 * v1 + 16 * v0) * d + (3 * a0 - 2 * a1) * d**2) / (2 * d**4),
            (12 * (p1 - p0) - 6 * (v1 + v0) * d - (a0 - a1) * d**2) / (2 * d**5)]


def check_points(points: Sequence[TrajectoryPoint]) -> None:
    """TrajectoryError unless the points are usable.

    They must be non-empty, finite, in strictly increasing time from 0 on, and alike: every
    point with a velocity or none, every point with an acceleration or none, accelerations only
    with velocities (as joint_trajectory_controller requires).
    """
    if not points:
        raise TrajectoryError('no points')
    for i, p in enumerate(points):
        values = [p.time, p.position] + [x for x in (p.velocity, p.acceleration) if x is not None]
        if not all(math.isfinite(x) for x in values):
            raise TrajectoryError(f'point {i} is not finite: {p}')
        if p.time < 0.0:
            raise TrajectoryError(f'point {i}: time_from_start {p.time:g} s is negative')
        if i and p.time <= points[i - 1].time:
            raise TrajectoryError(f'point {i}: time_from_start {p.time:g} s is not after the '
                                  f'previous point ({points[i - 1].time:g} s)')
        if (p.velocity is None) != (points[0].velocity is None) or \
                (p.acceleration is None) != (points[0].acceleration is None):
            raise TrajectoryError(f'point {i} gives other derivatives than point 0')
    if points[0].acceleration is not None and points[0].velocity is None:
        raise TrajectoryError('accelerations without velocities')


class TrajectoryReference:
    """theta_d(t) along ``points`` from time ``start`` on; ``previous`` before that."""

    def __init__(self, points: Sequence[TrajectoryPoint], start: float,
                 previous: Reference) -> None:
        check_points(points)
        self.start = start
        self.previous = previous
        order = ('linear' if points[0].velocity is None else
                 'cubic' if points[0].acceleration is None else 'quintic')
        self.segments: List[_Segment] = []
        state, time = previous.sample(start), start
        for point in points:
            duration = start + point.time - time
            if duration > 0.0:      # a first point at time 0 is a jump to it
                self.segments.append(_Segment(time, duration,
                                              _coefficients(state, point, duration, order)))
            state = ReferenceSample(point.position, point.velocity or 0.0,
                                    point.acceleration or 0.0)
            time = start + point.time
        self.end = time
        self.final = ReferenceSample(points[-1].position, 0.0, 0.0)
        self._starts = [s.start for s in self.segments]

    def sample(self, t: float) -> ReferenceSample:
        if t < self.start:
            return self.previous.sample(t)
        if t >= self.end:
            return self.final
        return self.segments[max(bisect.bisect_right(self._starts, t) - 1, 0)].sample(t)
