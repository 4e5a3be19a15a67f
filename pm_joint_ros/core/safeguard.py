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

"""Keeps a non-finite number from ever reaching the valve.

If the adaptive weights or the command become non-finite (NaN or inf), the weights are put back
to their initial values and the ``pd`` law, which has no state to lose, gives that step's command.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Optional

from .control_law import ControlLaw, ControlOutput, Law, StepCoefficients
from .deadzone_inverse import AdaptiveDeadZoneInverse
from .reference import ReferenceSample


class SafeguardedController:
    """A ControlLaw whose every command is finite; counts the resets it needed."""

    def __init__(self, adaptive: ControlLaw) -> None:
        self.adaptive = adaptive
        self.numeric_resets = 0

    @property
    def deadzone_inverse(self) -> Optional[AdaptiveDeadZoneInverse]:
        return self.adaptive.deadzone_inverse

    def coefficients(self, dt: float) -> StepCoefficients:
        return self.adaptive.coefficients(dt)

    def norms(self) -> Dict[str, Optional[float]]:
        return self.adaptive.norms()

    def reset(self) -> None:
        self.adaptive.reset()

    def step(self, y1: float, y2: float, ref: ReferenceSample, dt: float,
             r_inverse: Any = None) -> ControlOutput:
        out = self.adaptive.step(y1, y2, ref, dt, r_inverse)
        if math.isfinite(out.u) and self.adaptive.weights_finite():
            return out
        self.adaptive.reset()
        self.numeric_resets += 1
        return ControlLaw(gains=self.adaptive.gains, structure=self.adaptive.structure,
                          law=Law.PD, limits=self.adaptive.limits).step(y1, y2, ref, dt)
