"""Keeps a non-finite number from ever reaching the valve.

If the adaptive weights or the command become non-finite (NaN or inf), the weights are put back
to their initial values and the ``pd`` law, which has no state to lose, gives that step's command.
"""
from __future__ import annotations

import math

from .control_law import AdaptiveController, ControlOutput, Law
from .reference import ReferenceSample


class SafeguardedController:
    """An AdaptiveController whose every command is finite; counts the resets it needed."""

    def __init__(self, law: AdaptiveController) -> None:
        self.law = law
        self.numeric_resets = 0

    def step(self, y1: float, y2: float, ref: ReferenceSample, dt: float) -> ControlOutput:
        out = self.law.step(y1, y2, ref, dt)
        if math.isfinite(out.u) and self.law.weights_finite():
            return out
        self.law.reset()
        self.numeric_resets += 1
        return AdaptiveController(self.law.gains, self.law.structure, Law.PD).step(
            y1, y2, ref, dt)
