"""Reference trajectories theta_d(t) with analytic first and second derivatives (Sec. III-A)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol, Sequence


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

    amplitude: float = 1.0
    frequency: float = 1.0
    offset: float = 0.0
    phase: float = 0.0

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

    amplitudes: Sequence[float] = (0.5, 0.3)
    frequencies: Sequence[float] = (1.0, 2.7)
    offset: float = 0.0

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

    start: float = 0.0
    goal: float = 0.5
    step_time: float = 1.0
    duration: float = 1.0

    def __post_init__(self) -> None:
        if not self.duration > 0.0:
            raise ValueError(f'step_duration = {self.duration} must be > 0')

    def sample(self, t: float) -> ReferenceSample:
        tau = min(max((t - self.step_time) / self.duration, 0.0), 1.0)
        span = self.goal - self.start
        if tau in (0.0, 1.0):
            return ReferenceSample(self.start + span * tau, 0.0, 0.0)
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / self.duration
        dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / self.duration**2
        return ReferenceSample(self.start + span * s, span * ds, span * dds)
