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

"""Adaptive inverse of an unknown nonsymmetric dead-zone (after Tao and Kokotovic), smooth at 0.

The dead-zone of Sec. II-A with slopes (docs/design.md §2), ``D(u) = m_r (u - b_r)`` for ``u >=
b_r`` (``b_r = b2``), ``m_l (u - b_l)`` for ``u <= b_l`` (``b_l = b1``), 0 in between, has the
inverse ``u = b_r + q_r v`` for ``v > 0`` and ``u = b_l + q_l v`` for ``v < 0``, with ``q = 1/m``.
That inverse is linear in its parameters ``phi* = [b_r, q_r, b_l, q_l]``. The controller never sees
``phi*``: it keeps an estimate ``phi`` and sends ``u = phi^T psi(v)`` with the regressor

    psi(v) = [s, s v, 1 - s, (1 - s) v],   s = (1 + tanh(v_f / epsilon)) / 2

(``v_f``: the desired output low-passed with time constant ``tau``; it picks the branch, so that
a desired output wavering around 0 does not make ``u`` jump between the breakpoints). On the
right branch (``s = 1``), whenever ``u >= b_r``,

    D(u) - v = m_r (u - b_r) - v = m_r (phi - phi*)^T psi(v),

and the same with ``m_l`` on the left: the output error is linear in the parameter error, with an
unknown positive factor. In the filtered-error dynamics ``r' = ... + b0 (D(u) - v)`` (eqs.
(9)-(12)) the gradient law ``phi' = -Gamma r psi / n`` cancels, for ``n = 1``, the cross term of
``r^2/2 + (b0 m / 2) phi_tilde^T Gamma^-1 phi_tilde`` without knowing ``b0`` or ``m``. The
normalization ``n = 1 + (r / r_n)^2`` leaves the law unchanged in steady state (``|r| << r_n``)
and stops the start-up transient (``|r|`` of several rad/s, caused by ``y(0)``, not by the
dead-zone) from driving the estimates. A projection onto a box of prior bounds keeps every
estimate bounded and every slope positive. The discrete-time argument and its assumptions are in
docs/compensator.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .parameter_fields import ParameterError, check_fields, parameter


@dataclass(frozen=True)
class InverseBounds:
    """Prior bounds of the dead-zone, the box the estimates are projected onto.

    Only bounds, never the values: slopes in [slope_min, slope_max], breakpoints within
    breakpoint_max of zero. The initial estimate has breakpoints 0 and the steepest slope
    allowed, slope_max: the loop gain ``b0 m q`` then starts at or below ``b0``, never above.
    """

    slope_min: float = parameter(0.25, 'adaptive_inverse: prior lower bound of the dead-zone '
                                 'slopes (projection; fixed once started)', low=1e-3, high=1e3,
                                 name='inverse_slope_min')
    slope_max: float = parameter(2.0, 'adaptive_inverse: prior upper bound of the dead-zone '
                                 'slopes, also the initial estimate (projection; fixed once '
                                 'started)', low=1e-3, high=1e3, name='inverse_slope_max')
    breakpoint_max: float = parameter(20.0, 'adaptive_inverse: prior bound of |b1|, |b2| '
                                      '(projection; fixed once started)', unit='V', low=0.0,
                                      high=1e4, name='inverse_breakpoint_max')
    # not a bound: a fixed setting of the update, taken from the scenario file like the bounds
    update_margin: float = parameter(0.0, 'adaptive_inverse: the estimate learns only where the '
                                     'branch switch s is below the margin or above 1 - margin '
                                     '(inside the switch its error model does not hold); 0: '
                                     'always', low=0.0, high=0.49, name='inverse_update_margin')

    def __post_init__(self) -> None:
        check_fields(self)
        if self.slope_min > self.slope_max:
            raise ParameterError(f'slope bounds [{self.slope_min}, {self.slope_max}] must '
                                 'satisfy inverse_slope_min <= inverse_slope_max')


@dataclass(frozen=True)
class InverseGains:
    """Learning rates and shaping of the adaptive inverse (may change while running)."""

    rate_breakpoint: float   # gamma_b: learning rate of b_r, b_l
    rate_slope: float        # gamma_q: learning rate of q_r = 1/m_r, q_l = 1/m_l
    smoothing: float         # epsilon (V): width of the smooth switch between the branches
    branch_filter: float     # tau (s): time constant of the low-pass v_f choosing the branch
    normalization: float     # r_n (rad/s): the update is divided by n = 1 + (r / r_n)^2


class AdaptiveDeadZoneInverse:
    """The estimate phi = [b_r, q_r, b_l, q_l], the inverse u = phi^T psi(v) and its update."""

    def __init__(self, bounds: InverseBounds = InverseBounds()) -> None:
        self.bounds = bounds
        b_max = bounds.breakpoint_max
        self._low = np.array([0.0, 1.0 / bounds.slope_max, -b_max, 1.0 / bounds.slope_max])
        self._high = np.array([b_max, 1.0 / bounds.slope_min, 0.0, 1.0 / bounds.slope_min])
        self.phi = np.zeros(4)
        self.psi = np.zeros(4)
        self.v_filtered = 0.0
        self.blend = 0.5
        self.reset()

    def reset(self) -> None:
        """Back to the initial estimate: breakpoints 0, slopes slope_max (q = 1/slope_max)."""
        self.phi[:] = (0.0, self._low[1], 0.0, self._low[3])
        self.psi[:] = 0.0
        self.v_filtered = 0.0
        self.blend = 0.5

    def finite(self) -> bool:
        return bool(np.isfinite(self.phi).all() and math.isfinite(self.v_filtered))

    def command(self, v: float, gains: InverseGains, dt: float) -> float:
        """u = phi^T psi(v): the input the estimated dead-zone turns into the output v."""
        self.v_filtered += min(dt / gains.branch_filter, 1.0) * (v - self.v_filtered)
        s = 0.5 * (1.0 + math.tanh(self.v_filtered / gains.smoothing))
        self.blend = s
        psi = self.psi
        psi[0], psi[1], psi[2], psi[3] = s, s * v, 1.0 - s, (1.0 - s) * v
        return float(np.dot(self.phi, psi))

    def output_estimate(self, u: float) -> float:
        """D_hat(u): the output of the estimated dead-zone for the command u (for the observer)."""
        b_r, q_r, b_l, q_l = self.phi
        if u > b_r:
            return (u - b_r) / q_r
        if u < b_l:
            return (u - b_l) / q_l
        return 0.0

    def update(self, r: float, gains: InverseGains, dt: float) -> None:
        """phi <- Proj(phi - dt Gamma r psi / n), psi of the last command (forward Euler).

        With ``update_margin`` > 0, phi is held while the last command's blend s is within
        (margin, 1 - margin): there the branch is not clear.
        """
        margin = self.bounds.update_margin
        if margin > 0.0 and margin < self.blend < 1.0 - margin:
            return
        scale = dt * r / (1.0 + (r / gains.normalization) ** 2)
        step_b, step_q = scale * gains.rate_breakpoint, scale * gains.rate_slope
        psi = self.psi
        self.phi[0] -= step_b * psi[0]
        self.phi[1] -= step_q * psi[1]
        self.phi[2] -= step_b * psi[2]
        self.phi[3] -= step_q * psi[3]
        np.clip(self.phi, self._low, self._high, out=self.phi)
