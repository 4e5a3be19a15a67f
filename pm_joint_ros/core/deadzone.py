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

"""The actuator: input limit (valve saturation), then a nonsymmetric dead-zone (Sec. II-A)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from .parameter_fields import check_fields, parameter


@dataclass(frozen=True)
class DeadZone:
    """D(u) = s_l (u - b1) for u <= b1, 0 inside (b1, b2), s_r (u - b2) for u >= b2.

    ``lower`` is b1 (<= 0), ``upper`` is b2 (>= 0); the paper has b1 = -3, b2 = 4, unit slopes.
    """

    lower: float = parameter(0.0, 'Dead-zone lower bound b1 (<= 0)', unit='V', low=-1e3,
                             high=0.0, dynamic=True, name='deadzone_lower')
    upper: float = parameter(0.0, 'Dead-zone upper bound b2 (>= 0)', unit='V', low=0.0,
                             high=1e3, dynamic=True, name='deadzone_upper')
    slope_lower: float = parameter(1.0, 'Dead-zone slope s_l below b1', low=1e-3, high=1e3,
                                   dynamic=True)
    slope_upper: float = parameter(1.0, 'Dead-zone slope s_r above b2', low=1e-3, high=1e3,
                                   dynamic=True)

    def __post_init__(self) -> None:
        check_fields(self)

    def output(self, u: float) -> float:
        """D(u): the actuator output for input u."""
        if u <= self.lower:
            return self.slope_lower * (u - self.lower)
        if u >= self.upper:
            return self.slope_upper * (u - self.upper)
        return 0.0

    def inverse(self, v: float) -> float:
        """The input that produces output v (the oracle's exact inverse, docs/design.md §4)."""
        if v > 0.0:
            return self.upper + v / self.slope_upper
        if v < 0.0:
            return self.lower + v / self.slope_lower
        return 0.0


@dataclass(frozen=True)
class Actuator:
    """Valve saturation |u| <= limit (0 or inf: none), then the dead-zone."""

    deadzone: DeadZone = DeadZone()
    limit: float = parameter(0.0, 'Valve input limit |u| <= input_limit before the dead-zone; '
                             '0 means none', unit='V', low=0.0, high=1e6, dynamic=True,
                             name='input_limit')

    def __post_init__(self) -> None:
        if self.limit != math.inf:
            check_fields(self)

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
