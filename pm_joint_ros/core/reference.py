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

"""Reference trajectories theta_d(t) with analytic first and second derivatives (Sec. III-A)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, NamedTuple, Protocol, Sequence

from .parameter_fields import check_fields, parameter


class ReferenceSample(NamedTuple):
    """theta_d, theta_d', theta_d'' at one instant (rad, rad/s, rad/s^2)."""

    position: float
    velocity: float
    acceleration: float


class Reference(Protocol):
    def sample(self, t: float) -> ReferenceSample: ...


@dataclass(frozen=True)
class Sine:
    """theta_d = amplitude sin(frequency t + phase) + offset; the paper's is sin(t)."""

    amplitude: float
    frequency: float
    offset: float
    phase: float

    def sample(self, t: float) -> ReferenceSample:
        w = self.frequency
        angle = w * t + self.phase
        s, c = math.sin(angle), math.cos(angle)
        return ReferenceSample(self.amplitude * s + self.offset,
                               self.amplitude * w * c,
                               -self.amplitude * w * w * s)


@dataclass(frozen=True)
class MultiSine:
    """A sum of sines around an offset: rich excitation for the adaptive laws."""

    amplitudes: Sequence[float]
    frequencies: Sequence[float]
    offset: float

    def __post_init__(self) -> None:
        if len(self.amplitudes) != len(self.frequencies) or not self.amplitudes:
            raise ValueError('multisine_amplitudes and multisine_frequencies must be non-empty '
                             f'and of equal length (got {len(self.amplitudes)} and '
                             f'{len(self.frequencies)})')

    def sample(self, t: float) -> ReferenceSample:
        pos, vel, acc = self.offset, 0.0, 0.0
        for a, w in zip(self.amplitudes, self.frequencies):
            s, c = math.sin(w * t), math.cos(w * t)
            pos += a * s
            vel += a * w * c
            acc -= a * w * w * s
        return ReferenceSample(pos, vel, acc)


@dataclass(frozen=True)
class MinimumJerkStep:
    """A smoothed step from ``start`` to ``goal`` over [step_time, step_time + duration]."""

    start: float
    goal: float
    step_time: float
    duration: float   # > 0

    def sample(self, t: float) -> ReferenceSample:
        tau = min(max((t - self.step_time) / self.duration, 0.0), 1.0)
        span = self.goal - self.start
        if tau in (0.0, 1.0):
            return ReferenceSample(self.start + span * tau, 0.0, 0.0)
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / self.duration
        dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / self.duration**2
        return ReferenceSample(self.start + span * s, span * ds, span * dds)


REJOIN_SPAN = 40.0   # time constants after which a rejoined reference is its base again


class RejoinedReference:
    """``base`` joined from a state off it: theta_d(t) + o(t - start), o decaying to 0.

    docs/actuator_sensor.md §10. A new plant starts where it starts, the reference where the
    controller's clock has it: the first error can be the reference's whole swing, and the law
    answers it with its command limit. ``o(s) = (a + b s) exp(-s / tau)`` is critically damped,
    ``a`` the angle's offset at ``start`` and ``o'(0)`` the velocity's, so the joined reference
    begins at the state and reaches ``base`` smoothly; its added acceleration is at most
    ``|o''(0)| = |2 o'(0) + a / tau| / tau``. From ``REJOIN_SPAN`` tau on it is ``base`` exactly.
    """

    def __init__(self, base: Reference, start: float, position: float, velocity: float,
                 time_constant: float) -> None:
        self.base = base
        self.start = start
        self.tau = time_constant
        at = base.sample(start)
        self.a = position - at.position
        self.b = velocity - at.velocity + self.a / time_constant

    def sample(self, t: float) -> ReferenceSample:
        ref = self.base.sample(t)
        s = t - self.start
        if not 0.0 <= s < REJOIN_SPAN * self.tau:
            return ref
        decay, offset = math.exp(-s / self.tau), self.a + self.b * s
        return ReferenceSample(ref.position + offset * decay,
                               ref.velocity + (self.b - offset / self.tau) * decay,
                               ref.acceleration + (offset / self.tau - 2.0 * self.b)
                               / self.tau * decay)


def rejoined(reference: Reference, start: float, position: float, velocity: float,
             time_constant: float) -> Reference:
    """``reference`` joined from the state (position, velocity) at ``start`` (tau 0: as it is).

    A reference joined before is joined again from its base.
    """
    if time_constant <= 0.0:
        return reference
    if isinstance(reference, RejoinedReference):
        reference = reference.base
    return RejoinedReference(reference, start, position, velocity, time_constant)


@dataclass(frozen=True)
class ReferenceParameters:
    """Which reference the controller follows, and its settings (the controller's parameters)."""

    reference: str = parameter('sine', 'Reference trajectory theta_d(t): sine, multisine or '
                               'min_jerk_step', choices=('sine', 'multisine', 'min_jerk_step'))
    reference_amplitude: float = parameter(1.0, 'Sine amplitude', unit='rad', low=0.0, high=10.0)
    reference_frequency: float = parameter(1.0, 'Sine angular frequency', unit='rad/s', low=0.0,
                                           high=1e3)
    reference_offset: float = parameter(0.0, 'Offset of the sine and the multisine', unit='rad',
                                        low=-10.0, high=10.0)
    reference_phase: float = parameter(0.0, 'Sine phase', unit='rad', low=-10.0, high=10.0)
    multisine_amplitudes: List[float] = parameter([0.5, 0.3], 'Multisine amplitudes',
                                                  unit='rad')
    multisine_frequencies: List[float] = parameter([1.0, 2.7], 'Multisine angular frequencies',
                                                   unit='rad/s')
    step_start: float = parameter(0.0, 'Minimum-jerk step: start angle', unit='rad', low=-10.0,
                                  high=10.0)
    step_goal: float = parameter(0.5, 'Minimum-jerk step: goal angle', unit='rad', low=-10.0,
                                 high=10.0)
    step_time: float = parameter(1.0, 'Minimum-jerk step: start time', unit='s', low=0.0,
                                 high=1e6)
    step_duration: float = parameter(1.0, 'Minimum-jerk step: duration', unit='s', low=1e-3,
                                     high=1e6)

    def __post_init__(self) -> None:
        check_fields(self)

    def trajectory(self) -> Reference:
        """The reference these settings describe."""
        if self.reference == 'sine':
            return Sine(self.reference_amplitude, self.reference_frequency,
                        self.reference_offset, self.reference_phase)
        if self.reference == 'multisine':
            return MultiSine(tuple(self.multisine_amplitudes), tuple(self.multisine_frequencies),
                             self.reference_offset)
        return MinimumJerkStep(self.step_start, self.step_goal, self.step_time,
                               self.step_duration)
