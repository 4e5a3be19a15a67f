"""The actuator: input limit (valve saturation) followed by a nonsymmetric dead-zone (Sec. II-A)."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class DeadZone:
    """D(u) = s_l (u - b1) for u <= b1, 0 inside (b1, b2), s_r (u - b2) for u >= b2.

    ``lower`` is b1 (<= 0), ``upper`` is b2 (>= 0); the paper has b1 = -3, b2 = 4, unit slopes.
    """

    lower: float = 0.0
    upper: float = 0.0
    slope_lower: float = 1.0
    slope_upper: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lower) and self.lower <= 0.0):
            raise ValueError(f'deadzone_lower (b1) = {self.lower} must be finite and <= 0')
        if not (math.isfinite(self.upper) and self.upper >= 0.0):
            raise ValueError(f'deadzone_upper (b2) = {self.upper} must be finite and >= 0')
        for name, slope in (('slope_lower', self.slope_lower), ('slope_upper', self.slope_upper)):
            if not (math.isfinite(slope) and slope > 0.0):
                raise ValueError(f'{name} = {slope} must be finite and > 0')

    def output(self, u: float) -> float:
        """D(u): the actuator output for input u."""
        if u <= self.lower:
            return self.slope_lower * (u - self.lower)
        if u >= self.upper:
            return self.slope_upper * (u - self.upper)
        return 0.0

    def inverse(self, v: float) -> float:
        """The input that produces output v (the oracle's exact inverse, SPEC §4)."""
        if v > 0.0:
            return self.upper + v / self.slope_upper
        if v < 0.0:
            return self.lower + v / self.slope_lower
        return 0.0


@dataclass(frozen=True)
class Actuator:
    """Valve saturation |u| <= limit (0 or inf: none), then the dead-zone."""

    deadzone: DeadZone = DeadZone()
    limit: float = 0.0

    def __post_init__(self) -> None:
        if math.isnan(self.limit) or self.limit < 0.0:
            raise ValueError(f'input_limit = {self.limit} must be >= 0 (0 or inf: no limit)')

    @property
    def has_limit(self) -> bool:
        return 0.0 < self.limit < math.inf

    def saturate(self, u: float) -> float:
        if self.has_limit:
            return min(max(u, -self.limit), self.limit)
        return u

    def output(self, u: float) -> float:
        """V = D(sat(u))."""
        return self.deadzone.output(self.saturate(u))
