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
from operator import attrgetter
from typing import Any, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .operations import ONE_RUN, Ops, Runs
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


class InverseSteps(NamedTuple):
    """The inverse's gains as its step uses them for one period dt."""

    filter_gain: Any         # min(dt / tau, 1): the branch filter's step
    smoothing: Any           # epsilon
    normalization: Any       # r_n
    rates: Any               # dt Gamma's diagonal: [gamma_b, gamma_q, gamma_b, gamma_q]
    dt: float


def inverse_steps(gains: Any, dt: float, ops: Ops = ONE_RUN) -> InverseSteps:
    """``InverseSteps`` of one run's ``InverseGains`` (of each run's, for ``Runs``)."""
    rate_b = ops.gather(gains, attrgetter('rate_breakpoint'))
    rate_q = ops.gather(gains, attrgetter('rate_slope'))
    return InverseSteps(ops.minimum(dt / ops.gather(gains, attrgetter('branch_filter')), 1.0),
                        ops.gather(gains, attrgetter('smoothing')),
                        ops.gather(gains, attrgetter('normalization')),
                        np.stack([rate_b, rate_q, rate_b, rate_q], axis=-1), dt)


class AdaptiveDeadZoneInverse:
    """The estimate phi = [b_r, q_r, b_l, q_l], the inverse u = phi^T psi(v) and its update.

    One run's (``ops`` ``ONE_RUN``), or B runs' over a leading axis (``stacked``).
    """

    def __init__(self, bounds: InverseBounds = InverseBounds()) -> None:
        self.ops: Ops = ONE_RUN
        self.bounds = bounds
        self._setup()

    @classmethod
    def stacked(cls, inverses: Sequence[AdaptiveDeadZoneInverse]) -> AdaptiveDeadZoneInverse:
        """B inverses as one, their estimates and filters as they are now."""
        batch = cls.__new__(cls)
        batch.ops = ops = Runs(len(inverses))
        batch.bounds = tuple(inv.bounds for inv in inverses)
        batch._setup()
        batch.phi = ops.gather(inverses, attrgetter('phi'))
        batch.psi = ops.gather(inverses, attrgetter('psi'))
        batch.v_filtered = ops.gather(inverses, attrgetter('v_filtered'))
        batch.blend = ops.gather(inverses, attrgetter('blend'))
        return batch

    def _setup(self) -> None:
        """The projection's box and the update margin, from the bounds."""
        ops = self.ops
        self._low = ops.gather(self.bounds, lambda b: np.array(
            [0.0, 1.0 / b.slope_max, -b.breakpoint_max, 1.0 / b.slope_max]))
        self._high = ops.gather(self.bounds, lambda b: np.array(
            [b.breakpoint_max, 1.0 / b.slope_min, 0.0, 1.0 / b.slope_min]))
        self._margin = ops.gather(self.bounds, attrgetter('update_margin'))
        self._holds = bool(np.any(np.greater(self._margin, 0.0)))
        self._steps: Optional[InverseSteps] = None
        self._steps_of: Tuple[Any, float] = (None, math.nan)
        self.reset()

    def reset(self) -> None:
        """Back to the initial estimate: breakpoints 0, slopes slope_max (q = 1/slope_max)."""
        ops, low = self.ops, self._low
        self.phi = ops.array(4)
        self.phi[..., 1] = low[..., 1]
        self.phi[..., 3] = low[..., 3]
        self.psi = ops.array(4)
        self.v_filtered = ops.zeros()
        self.blend = ops.zeros() + 0.5

    def finite(self) -> bool:
        return bool(np.isfinite(self.phi).all() and np.isfinite(self.v_filtered).all())

    def _steps_for(self, gains: Any, dt: float) -> InverseSteps:
        if self._steps_of[0] is not gains or self._steps_of[1] != dt:
            self._steps = inverse_steps(gains, dt, self.ops)
            self._steps_of = (gains, dt)
        return self._steps

    def command(self, v: Any, gains: Any, dt: float) -> Any:
        """u = phi^T psi(v): the input the estimated dead-zone turns into the output v."""
        ops, steps = self.ops, self._steps_for(gains, dt)
        self.v_filtered = self.v_filtered + steps.filter_gain * (v - self.v_filtered)
        s = 0.5 * (1.0 + ops.tanh(self.v_filtered / steps.smoothing))
        self.blend = s
        psi = self.psi
        psi[..., 0], psi[..., 1], psi[..., 2], psi[..., 3] = s, s * v, 1.0 - s, (1.0 - s) * v
        return ops.dot(self.phi, psi)

    def output_estimate(self, u: Any) -> Any:
        """D_hat(u): the output of the estimated dead-zone for the command u (for the observer)."""
        ops = self.ops
        b_r, q_r, b_l, q_l = ops.components(self.phi)
        return ops.where(u > b_r, (u - b_r) / q_r, ops.where(u < b_l, (u - b_l) / q_l, 0.0))

    def update(self, r: Any, gains: Any, dt: float) -> None:
        """phi <- Proj(phi - dt Gamma r psi / n), psi of the last command (forward Euler).

        With ``update_margin`` > 0, phi is held while the last command's blend s is within
        (margin, 1 - margin): there the branch is not clear.
        """
        ops, steps = self.ops, self._steps_for(gains, dt)
        ratio = r / steps.normalization
        # ratio * ratio, not ** 2: a float's ** is libm's pow, which is not always the product
        # that an array's ** 2 is (np.square)
        scale = steps.dt * r / (1.0 + ratio * ratio)
        phi = self.phi - (ops.per_run(scale) * steps.rates) * self.psi
        np.clip(phi, self._low, self._high, out=phi)
        if self._holds:
            margin, blend = self._margin, self.blend
            hold = (margin > 0.0) & (margin < blend) & (blend < 1.0 - margin)
            phi = ops.where_rows(hold, self.phi, phi)
        self.phi = phi
