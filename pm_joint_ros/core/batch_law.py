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

"""The controller's side of B closed loops: every law, the oracle and the observer, per run.

``BatchLaw`` holds B ``AdaptiveController`` of one law and network size (their gains, limits and
adaptive state as arrays) and its ``step`` is ``AdaptiveController.step`` per run, operation for
operation, equation numbers as there; likewise ``BatchInverse`` (``AdaptiveDeadZoneInverse``),
``BatchOracle`` (``OracleInverse``), ``BatchObserver`` (``ExtendedStateObserver``) and
``BatchEstimating`` (``StateEstimatingController``). A step gives the scalar ``ControlOutput``
with an array per field (a float where every run has the same). Values the scalar step
recomputes each period from fixed gains (``1 - dt gamma I``, ``min(dt / tau, 1)``) are computed
once: the same operations on the same numbers.
"""
from __future__ import annotations

import math
from collections import deque
from typing import Deque, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .batch_ops import (column, dot_rows, each, matrix_vector, py_max, py_min, saturation,
                        vector_matrix)
from .batch_plant import BatchDeadZone, fields
from .control_law import AdaptiveController, ControlOutput, OracleInverse
from .deadzone_inverse import AdaptiveDeadZoneInverse
from .network import sigmoid
from .observer import ExtendedStateObserver, StateEstimatingController, observer_matrices

Array = Union[np.ndarray, float]


def command_ranges(ranges: Sequence[Optional[Tuple[float, float]]]
                   ) -> Tuple[np.ndarray, np.ndarray, bool]:
    """(low, high, any limited): a run without a range has (-inf, inf), which clips nothing."""
    full = [r or (-math.inf, math.inf) for r in ranges]
    return column(r[0] for r in full), column(r[1] for r in full), \
        any(r is not None for r in ranges)


class BatchInverse:
    """``AdaptiveDeadZoneInverse`` per run: phi, psi(v), the branch filter, the update."""

    def __init__(self, inverses: Sequence[AdaptiveDeadZoneInverse], gains: Sequence,
                 dt: float) -> None:
        self.phi = np.stack([inv.phi for inv in inverses])
        self.psi = np.stack([inv.psi for inv in inverses])
        self.low = np.stack([inv._low for inv in inverses])
        self.high = np.stack([inv._high for inv in inverses])
        self.v_filtered = column(inv.v_filtered for inv in inverses)
        self.blend = column(inv.blend for inv in inverses)
        (self.margin,) = fields([inv.bounds for inv in inverses], 'update_margin')
        shaping = [g.inverse for g in gains]
        rate_b, rate_q, self.smoothing, tau, self.r_n = fields(
            shaping, 'rate_breakpoint', 'rate_slope', 'smoothing', 'branch_filter',
            'normalization')
        self.rates = np.stack([rate_b, rate_q, rate_b, rate_q], axis=1)   # of b_r, q_r, b_l, q_l
        self.filter_gain = py_min(dt / tau, 1.0)
        self.holds = bool((self.margin > 0.0).any())
        self.dt = dt

    def command(self, v: np.ndarray) -> np.ndarray:
        """u = phi^T psi(v)."""
        self.v_filtered = self.v_filtered + self.filter_gain * (v - self.v_filtered)
        s = 0.5 * (1.0 + each(math.tanh, self.v_filtered / self.smoothing))
        self.blend = s
        psi = self.psi
        psi[:, 0], psi[:, 1], psi[:, 2], psi[:, 3] = s, s * v, 1.0 - s, (1.0 - s) * v
        return dot_rows(self.phi, psi)

    def output_estimate(self, u: np.ndarray) -> np.ndarray:
        """D_hat(u)."""
        b_r, q_r, b_l, q_l = self.phi.T
        return np.where(u > b_r, (u - b_r) / q_r, np.where(u < b_l, (u - b_l) / q_l, 0.0))

    def update(self, r: np.ndarray) -> None:
        """phi <- Proj(phi - dt Gamma r psi / n) where the branch is clear (update_margin)."""
        scale = self.dt * r / (1.0 + (r / self.r_n) ** 2)
        # phi_j - (scale gamma_j) psi_j: the scalar's step_b, step_q times psi
        phi = self.phi - (scale[:, None] * self.rates) * self.psi
        np.clip(phi, self.low, self.high, out=phi)
        if self.holds:
            margin, blend = self.margin, self.blend
            hold = (margin > 0.0) & (margin < blend) & (blend < 1.0 - margin)
            phi = np.where(hold[:, None], self.phi, phi)
        self.phi = phi


class BatchLaw:
    """B ``AdaptiveController`` of one law and network size; ``step`` is theirs per run."""

    def __init__(self, laws: Sequence[AdaptiveController], dt: float,
                 estimate_output: bool = False) -> None:
        first = laws[0]
        if any(c.law is not first.law or c.structure.hidden_dynamics !=
               first.structure.hidden_dynamics or c.structure.hidden_compensator !=
               first.structure.hidden_compensator for c in laws):
            raise ValueError('a batch has one law and one network size')
        self.adapts, self.compensates = first.adapts, first.compensates
        gains = [c.gains for c in laws]
        (self.k, self.feedback_gain, self.alpha, self.xi, rate_va, rate_vb, rate_wb, rate_zeta,
         leak_va, leak_vb, leak_wb, self.leak_zeta) = fields(
            gains, 'k', 'feedback_gain', 'alpha', 'xi', 'rate_va', 'rate_vb', 'rate_wb',
            'rate_zeta', 'leak_va', 'leak_vb', 'leak_wb', 'leak_zeta')
        self.low, self.high, self.limited = command_ranges([c.command_range for c in laws])
        (self.zeta_max,) = fields(laws, 'zeta_max')
        self.bounded = bool(np.isfinite(self.zeta_max).any())
        self.xi_2 = self.xi * self.xi
        self.estimate_output = estimate_output     # v_hat: only an observer uses it
        # the weight laws' factors as the scalar step forms them: w (1 - dt gamma I) and
        # (dt gamma r) (...)
        self.decay_va = (1.0 - dt * rate_va * leak_va)[:, None]
        self.decay_vb = (1.0 - dt * rate_vb * leak_vb)[:, None]
        self.decay_wb = (1.0 - dt * rate_wb * leak_wb)[:, None, None]
        self.dt_va, self.dt_vb, self.dt_wb, self.dt_zeta = (dt * rate_va, dt * rate_vb,
                                                            dt * rate_wb, dt * rate_zeta)
        self.w_a = np.stack([c.w_a for c in laws])
        self.v_a = np.stack([c.v_a for c in laws])
        self.w_b = np.stack([c.w_b for c in laws])
        self.v_b = np.stack([c.v_b for c in laws])
        (self.zeta,) = fields(laws, 'zeta')
        self.inverse = BatchInverse([c.inverse for c in laws], gains, dt) \
            if first.inverse is not None else None
        batch, n, m = len(laws), first.structure.hidden_dynamics, \
            first.structure.hidden_compensator
        self._psi_a = np.ones((batch, n + 1))
        self._psi_b = np.ones((batch, m + 1))
        self._y1 = np.ones((batch, 3))
        self._y2 = np.ones((batch, 5))
        self._norms_b = None if self.compensates else self._nn2_norms()
        self._squares_b = None
        if not self.compensates:
            norms_b = self._norms_b[0] + self._norms_b[1]
            self._squares_b = norms_b * norms_b

    def _nn2_norms(self) -> Tuple[np.ndarray, np.ndarray]:
        """||W_b||, ||V_b|| (constant unless NN2 adapts)."""
        w_b = self.w_b.reshape(len(self.w_b), -1)
        return np.sqrt(dot_rows(w_b, w_b)), np.sqrt(dot_rows(self.v_b, self.v_b))

    def norms(self) -> List[Dict[str, Optional[float]]]:
        """``AdaptiveController.norms`` of each run."""
        if not self.adapts:
            return [dict.fromkeys(('norm_Va', 'norm_Vb', 'norm_Wb', 'zeta'))] * len(self.zeta)
        return [{'norm_Va': float(np.linalg.norm(v_a)), 'norm_Vb': float(np.linalg.norm(v_b)),
                 'norm_Wb': float(np.linalg.norm(w_b)), 'zeta': float(zeta)}
                for v_a, v_b, w_b, zeta in zip(self.v_a, self.v_b, self.w_b, self.zeta)]

    def step(self, y1: np.ndarray, y2: np.ndarray, ref: Tuple[Array, Array, Array],
             r_inverse: Optional[np.ndarray] = None) -> ControlOutput:
        """u of every run from its state sampled now, then its weight laws advanced by dt."""
        position, velocity, acceleration = ref
        e1 = y1 - position
        e2 = y2 - velocity
        r = self.k * e1 + e2                                                # (7)
        y_d = -acceleration + self.k * e2                                   # (8)
        if not self.adapts:
            u = -y_d - self.feedback_gain * r
            if not self.limited:
                return ControlOutput(u, e1, e2, r, u, 0.0, 0.0, 0.0)
            u_sat, sigma = saturation(u, self.low, self.high)
            return ControlOutput(u_sat, e1, e2, r, u, 0.0, 0.0, 0.0, sigma)

        # NN1: g_hat = V_a^T Psi(W_a^T Y1)
        y_in1, psi_a = self._y1, self._psi_a
        y_in1[:, 0] = y1
        y_in1[:, 1] = y2
        hidden_a = vector_matrix(y_in1, self.w_a)
        psi_a[:, :-1] = sigmoid(hidden_a, out=hidden_a)
        g_hat = dot_rows(self.v_a, psi_a)
        u_dc = -g_hat - y_d - self.feedback_gain * r                        # (13)

        # NN2 input and output
        norm_wb, norm_vb = self._norms_b or self._nn2_norms()
        scaled_r, norms_b = r / self.alpha, norm_wb + norm_vb
        squares_b = norms_b * norms_b if self._squares_b is None else self._squares_b
        u_dl: Array = 0.0
        if self.compensates:
            y_in2, psi_b = self._y2, self._psi_b
            y_in2[:, 0] = u_dc
            y_in2[:, 1] = scaled_r
            y_in2[:, 2] = self.xi
            y_in2[:, 3] = norms_b
            z_b = vector_matrix(y_in2, self.w_b)
            s_b = sigmoid(z_b, out=psi_b[:, :-1])
            u_dl = dot_rows(self.v_b, psi_b)                                # (16)

        # robust term
        norm_y2 = np.sqrt(u_dc * u_dc + scaled_r * scaled_r + self.xi_2 + squares_b
                          + 1.0)                                            # ||Y2||
        p = 1.0 + norm_y2 + norm_wb * norm_y2 + norm_vb * norm_y2         # (20)
        th = each(math.tanh, r * p / self.alpha)
        u_dr = -self.zeta * p * th                                          # (22)
        if self.inverse is not None:
            v_desired = u_dc + u_dr
            u_dl = v_desired - self.inverse.command(v_desired)
        u = u_dc - u_dl + u_dr                                              # (10)
        sigma: Array = 1.0
        if self.limited:
            u, sigma = saturation(u, self.low, self.high)
        r_a = r * sigma                         # r itself where sigma is 1 (anti-windup)
        v_hat: Array = math.nan
        if self.inverse is not None:
            if self.estimate_output:
                v_hat = self.inverse.output_estimate(u)
            self.inverse.update(r_a if r_inverse is None else r_inverse * sigma)

        # weight laws, forward Euler over dt
        self.v_a *= self.decay_va                                           # (14)
        self.v_a += (self.dt_va * r_a)[:, None] * psi_a
        if self.compensates:
            ds = s_b * (1.0 - s_b)
            grad_wb = self.v_b[:, :-1] * ds
            step_vb = (self.dt_vb * r_a)[:, None]
            self.v_b *= self.decay_vb                                       # (17)
            self.v_b += step_vb * psi_b
            self.v_b[:, :-1] -= step_vb * (ds * z_b)
            self.w_b *= self.decay_wb                                       # (18)
            self.w_b += ((self.dt_wb * r_a)[:, None] * y_in2)[:, :, None] * grad_wb[:, None, :]
        zeta = self.zeta + self.dt_zeta * (r_a * p * th - self.leak_zeta * self.zeta)   # (23)
        self.zeta = np.where(zeta > self.zeta_max, self.zeta_max, zeta) if self.bounded \
            else zeta
        return ControlOutput(u, e1, e2, r, u_dc, u_dl, u_dr, g_hat, sigma, v_hat)


class BatchOracle:
    """``OracleInverse`` per run: the wrapped law's output through the true dead-zone's inverse."""

    def __init__(self, oracles: Sequence[OracleInverse], dt: float) -> None:
        self.law = BatchLaw([o.controller for o in oracles], dt)
        self.deadzone = BatchDeadZone([o.deadzone for o in oracles])
        self.low, self.high, self.limited = command_ranges([o.command_range for o in oracles])

    def norms(self) -> List[Dict[str, Optional[float]]]:
        return self.law.norms()

    def step(self, y1: np.ndarray, y2: np.ndarray, ref: Tuple[Array, Array, Array]
             ) -> ControlOutput:
        out = self.law.step(y1, y2, ref)
        u = self.deadzone.inverse(out.u)
        if self.limited:
            u = py_min(py_max(u, self.low), self.high)
        return out._replace(u=u, u_dl=out.u - u, v_hat=self.deadzone.output(u))


class BatchObserver:
    """``ExtendedStateObserver`` per run; one delay for the batch."""

    def __init__(self, observers: Sequence[ExtendedStateObserver], period: float) -> None:
        matrices = [observer_matrices(o.settings, period) for o in observers]
        self.a, self.b, self.gain = (np.stack([m[j] for m in matrices]) for j in range(3))
        (self.width,) = fields([o.settings for o in observers], 'deadband')
        self.z = np.zeros((len(observers), 3))
        self.started = False
        self._outputs: Deque[np.ndarray] = deque(
            [np.zeros(len(observers))] * observers[0].settings.delay)

    def estimate(self, position: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Correct with the angle measured now, then (theta, theta') predicted to now."""
        if not self.started:
            self.z[:, 0] = position
            self.started = True
        innovation = position - self.z[:, 0]
        width = self.width
        innovation = np.where(width > 0.0, np.copysign(
            py_max(np.abs(innovation) - width, 0.0), innovation), innovation)
        self.z = np.where((innovation != 0.0)[:, None], self.z + self.gain * innovation[:, None],
                          self.z)
        x = self.z
        for v in self._outputs:           # predict over the known delay
            x = matrix_vector(self.a, x) + self.b * v[:, None]
        return x[:, 0], x[:, 1]

    def advance(self, output: np.ndarray) -> None:
        """The output intended for this instant: store it, move z on by one instant."""
        self._outputs.append(output)
        v = self._outputs.popleft()
        self.z = matrix_vector(self.a, self.z) + self.b * v[:, None]


class BatchEstimating:
    """``StateEstimatingController`` per run: the law fed the measured state or the observer's."""

    def __init__(self, controllers: Sequence[StateEstimatingController], dt: float) -> None:
        laws = [c.law for c in controllers]
        first = controllers[0]
        self.law = BatchOracle(laws, dt) if isinstance(laws[0], OracleInverse) \
            else BatchLaw(laws, dt, estimate_output=first.observer is not None)
        self.observer = BatchObserver([c.observer for c in controllers], dt) \
            if first.observer is not None else None
        self.intended = BatchObserver([c.intended for c in controllers], dt) \
            if first.intended is not None else None

    def norms(self) -> List[Dict[str, Optional[float]]]:
        return self.law.norms()

    def step(self, y1: np.ndarray, y2: np.ndarray, ref: Tuple[Array, Array, Array]
             ) -> ControlOutput:
        if self.observer is None:
            return self.law.step(y1, y2, ref)
        position, velocity = self.observer.estimate(y1)
        if self.intended is None:
            out = self.law.step(position, velocity, ref)
        else:
            p2, v2 = self.intended.estimate(y1)
            out = self.law.step(position, velocity, ref,
                                self.law.k * (p2 - ref[0]) + v2 - ref[1])
            self.intended.advance((out.u_dc + out.u_dr) * out.sigma)
        intended = (out.u_dc + out.u_dr) * out.sigma
        self.observer.advance(np.where(np.isfinite(out.v_hat), out.v_hat, intended))
        return out
