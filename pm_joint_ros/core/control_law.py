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

"""The adaptive NN control law of Sec. III and its baselines (docs/design.md §4).

    r    = k e1 + e2                                        (7)
    Y_d  = -theta_d'' + k (y2 - theta_d')                   (8)
    u    = u_dc - u_dl + u_dr                               (10)
    u_dc = -g_hat - Y_d - K_r r                             (13)
    g_hat = V_a^T Psi(W_a^T Y1),  Y1 = [y1, y2, 1]          NN1, (14)
    u_dl  = V_b^T Psi(W_b^T Y2),  Y2 = [u_dc, r/alpha, xi, ||W_b|| + ||V_b||, 1]   NN2, (16)-(18)
    u_dr  = -zeta p tanh(r p / alpha)                       (22), (23)

The weight laws are integrated with forward Euler over one control period. The law
``adaptive_inverse`` replaces NN2 by an adaptive inverse of the dead-zone (deadzone_inverse.py):
``u = DI_hat(u_dc + u_dr)``, reported as ``u_dl = u_dc + u_dr - u`` so that (10) still holds.

Command limit (docs/actuator_sensor.md): with ``command_limit`` U > 0 the command (10) is clipped
to [-U, U] and every adaptation's gradient term is scaled by the fraction of the command that
reaches the valve, ``sigma = min(1, U / |u|)`` (leakages unchanged): the anti-windup. With U = 0
nothing changes (sigma = 1 exactly, no clipping).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Dict, NamedTuple, Optional, Tuple

import numpy as np

from .deadzone import DeadZone
from .deadzone_inverse import AdaptiveDeadZoneInverse, InverseBounds, InverseGains
from .network import sigmoid
from .parameter_fields import check_fields, parameter
from .reference import ReferenceSample


class Law(str, Enum):
    """Which control law runs: the paper's, or one of its ablations."""

    ADAPTIVE_NN = 'adaptive_nn'
    PD = 'pd'
    NN_NO_COMPENSATOR = 'nn_no_compensator'
    # nn_no_compensator followed by an adaptive dead-zone inverse (deadzone_inverse.py)
    ADAPTIVE_INVERSE = 'adaptive_inverse'


def gain(default: float, description: str, unit: str, low: float, high: float) -> float:
    """A gain field: changeable at run time, its default the ``default`` preset's."""
    return parameter(default, description, unit=unit, low=low, high=high, dynamic=True,
                     from_preset=True)


@dataclass(frozen=True)
class Gains:
    """Gains and learning rates; every one may change while the controller runs."""

    k: float = gain(8.0, 'k of (7): filtered error r = k e1 + e2', '1/s', 1e-3, 1e3)
    # K_r of (13), printed K_v in Sec. IV
    feedback_gain: float = gain(10.0, 'K_r of (13): feedback on r', '1/s', 0.0, 1e4)
    rate_va: float = gain(0.9, 'gamma_Va: learning rate of NN1 output weights (14)', '',
                          0.0, 1e3)
    rate_vb: float = gain(0.9, 'gamma_Vb: learning rate of NN2 output weights (17)', '',
                          0.0, 1e3)
    rate_wb: float = gain(0.3, 'gamma_Wb: learning rate of NN2 input weights (18)', '',
                          0.0, 1e3)
    rate_zeta: float = gain(0.1, 'gamma_zeta: learning rate of the robust gain (23)', '',
                            0.0, 1e3)
    leak_va: float = gain(0.005, 'I_Va: leakage of (14)', '', -1.0, 1e2)
    # the paper prints -0.005 for I_Vb and I_Wb (preset paper)
    leak_vb: float = gain(0.005, 'I_Vb: leakage of (17); negative values grow without bound',
                          '', -1.0, 1e2)
    leak_wb: float = gain(0.005, 'I_Wb: leakage of (18); negative values grow without bound',
                          '', -1.0, 1e2)
    leak_zeta: float = gain(0.05, 'I_zeta: leakage of (23)', '', -1.0, 1e2)
    # the paper has alpha = 0.01 (preset paper)
    alpha: float = gain(0.1, 'alpha: smoothing width of tanh in the robust term (22) and scale '
                        'of r in Y2', '', 1e-4, 1e2)
    xi: float = gain(0.01, 'xi: constant input of NN2 (Y2)', '', -1e2, 1e2)
    # the adaptive dead-zone inverse (law adaptive_inverse only; docs/compensator.md)
    rate_breakpoint: float = gain(1000.0, 'gamma_b: learning rate of the estimated dead-zone '
                                  'breakpoints (adaptive_inverse)', '', 0.0, 1e6)
    rate_slope: float = gain(1.0, 'gamma_q: learning rate of the estimated inverse slopes 1/m '
                             '(adaptive_inverse)', '', 0.0, 1e6)
    inverse_smoothing: float = gain(0.05, 'epsilon: width of the smooth switch between the two '
                                    'branches of the inverse (adaptive_inverse)', 'V', 1e-4, 1e2)
    branch_filter: float = gain(0.02, 'tau: time constant of the low-pass of the desired output '
                                'that chooses the branch of the inverse (adaptive_inverse)', 's',
                                1e-6, 1e2)
    inverse_normalization: float = gain(0.01, 'r_n: the inverse update is divided by '
                                        '1 + (r/r_n)^2 (adaptive_inverse)', 'rad/s', 1e-6, 1e6)

    def __post_init__(self) -> None:
        check_fields(self)

    @property
    def inverse(self) -> InverseGains:
        """The gains of the adaptive dead-zone inverse."""
        return InverseGains(self.rate_breakpoint, self.rate_slope, self.inverse_smoothing,
                            self.branch_filter, self.inverse_normalization)


PRESETS: Dict[str, Gains] = {
    # Sec. IV exactly, negative leakages included: not stable at 1 kHz (docs/design.md §4).
    'paper': Gains(alpha=0.01, leak_vb=-0.005, leak_wb=-0.005),
    # alpha = 0.1 and positive leakages: stable and smooth from 500 Hz up.
    'default': Gains(),
    # for adaptive_inverse: the default with alpha = 0.12, which keeps the sampled robust loop's
    # gain T b0 m q (K_r + zeta p^2 / alpha) below 2 on Case 2 with slopes up to 1.5 (C3 of
    # docs/compensator.md; alpha = 0.1 chatters on one of the 40 random dead-zones)
    'inverse': Gains(alpha=0.12),
    # for adaptive_inverse behind a valve whose range the controller knows (command_limit > 0):
    # inverse with I_zeta = 0.01. In steady state zeta's gradient is ~4e-5 (r ~ 3e-4), so the
    # loop runs on the zeta the saturated start leaves, and 0.05 leaks it away (0.005 / s): on the
    # 20 random physical joints 19 of 20 within 2e-4 rad instead of 17 (docs/actuator_sensor.md)
    'inverse_valve': Gains(alpha=0.12, leak_zeta=0.01),
    # for adaptive_inverse on an encoder without a velocity sensor (velocity_source: observer):
    # inverse_valve with a slower branch choice, tau = 0.2 s (the observer's quantization noise
    # in the desired output is amplified ~70x by the branch switch while the output crosses 0:
    # 24 of Case 2's 36 V/s); with I_zeta = 0.05 zeta leaks from 1.9 to 1.0 in 130 s and the
    # loop drifts into chatter
    'inverse_observer': Gains(alpha=0.12, leak_zeta=0.01, branch_filter=0.2),
}


@dataclass(frozen=True)
class NetworkStructure:
    """Sizes and initialization of NN1 and NN2; fixed for the life of a controller."""

    hidden_dynamics: int = parameter(11, 'n: hidden units of NN1, 3-n-1 (fixed once started)',
                                     low=1, high=10000)
    hidden_compensator: int = parameter(21, 'm: hidden units of NN2, 5-m-1 (fixed once started)',
                                        low=1, high=10000)
    initialization: str = parameter('constant', 'Initial weights: constant (the paper: every W '
                                    'initial_input_weight, every V initial_output_weight) or '
                                    'random (W uniform in +-initial_input_weight, seeded)',
                                    choices=('constant', 'random'))
    initial_output_weight: float = parameter(-0.1, 'Initial value of every V entry (the paper: '
                                             '-0.1)', low=-1e3, high=1e3)
    initial_input_weight: float = parameter(0.1, 'Initial W entries (constant) or their '
                                            'half-width (random)', low=-1e3, high=1e3)
    seed: int = parameter(0, 'Seed of the random initialization', low=0, high=2**31 - 1)

    def __post_init__(self) -> None:
        check_fields(self)

    def initial_weights(self) -> Dict[str, np.ndarray]:
        """W_a (3 x n), V_a (n+1), W_b (5 x m), V_b (m+1) as set at t = 0."""
        n, m = self.hidden_dynamics, self.hidden_compensator
        if self.initialization == 'constant':
            w_a = np.full((3, n), self.initial_input_weight)
            w_b = np.full((5, m), self.initial_input_weight)
        else:
            rng = np.random.default_rng(self.seed)
            half_width = abs(self.initial_input_weight)
            w_a = rng.uniform(-half_width, half_width, (3, n))
            w_b = rng.uniform(-half_width, half_width, (5, m))
        return {'W_a': w_a, 'V_a': np.full(n + 1, self.initial_output_weight),
                'W_b': w_b, 'V_b': np.full(m + 1, self.initial_output_weight)}


class ControlOutput(NamedTuple):
    """One control step: the command and the terms that make it up.

    ``u`` is the published command, within the command limit. ``sigma = u / u_wanted`` is the
    fraction of the law's unclipped command (10) that is published (1 when not clipped); when it
    is below 1, (10) holds for ``u / sigma``. ``v_hat``: the output the law expects the
    actuator to give for ``u``; NaN means ``(u_dc + u_dr) sigma`` (the intended output, clipped).
    """

    u: float
    e1: float
    e2: float
    r: float
    u_dc: float
    u_dl: float
    u_dr: float
    g_hat: float
    sigma: float = 1.0
    v_hat: float = math.nan


@dataclass(frozen=True)
class LawLimits:
    """What bounds the law: the valve's range it knows, and the robust gain's prior bound."""

    command_limit: float = parameter(0.0, "The valve's command range: every law publishes "
                                     '|u| <= command_limit and scales its adaptation by the part '
                                     'of the command the limit passes (anti-windup); 0 means '
                                     'none', unit='V', low=0.0, high=1e6)
    zeta_max: float = parameter(0.0, 'Prior upper bound of the robust gain zeta of (23): zeta is '
                                'projected onto zeta <= zeta_max, which keeps the sampled robust '
                                "loop's gain T b0 m q (K_r + zeta p^2 / alpha) below 2 after a "
                                'saturated start; 0 means none', low=0.0, high=1e6)

    def __post_init__(self) -> None:
        check_fields(self)

    @property
    def command_range(self) -> Optional[Tuple[float, float]]:
        """(-U, U) for a command limit U > 0; None without one."""
        return (-self.command_limit, self.command_limit) if self.command_limit > 0.0 else None


def saturation(u: float, low: float, high: float) -> Tuple[float, float]:
    """(clip(u, low, high), sigma): sigma = clipped / u, the anti-windup scale (1 inside)."""
    if u > high:
        return high, high / u
    if u < low:
        return low, low / u
    return u, 1.0


class AdaptiveController:
    """The control law of Sec. III (or an ablation), with its adaptive state."""

    def __init__(self, gains: Gains = PRESETS['default'],
                 structure: NetworkStructure = NetworkStructure(),
                 law: Law = Law.ADAPTIVE_NN,
                 inverse_bounds: InverseBounds = InverseBounds(),
                 limits: LawLimits = LawLimits()) -> None:
        self.gains = gains
        self.structure = structure
        self.law = Law(law)
        # the prior bound of zeta (none: inf); the command's range, None without a limit (the
        # law wrapped by the oracle gets the range of the actuator's output instead)
        self.zeta_max = limits.zeta_max if limits.zeta_max > 0.0 else math.inf
        self.limits = limits
        self.command_range: Optional[Tuple[float, float]] = limits.command_range
        self.inverse = AdaptiveDeadZoneInverse(inverse_bounds) \
            if self.law is Law.ADAPTIVE_INVERSE else None
        self.reset()

    def reset(self) -> None:
        """Put every adaptive weight and zeta back to its initial value."""
        weights = self.structure.initial_weights()
        self.w_a: np.ndarray = weights['W_a']
        self.v_a: np.ndarray = weights['V_a']
        self.w_b: np.ndarray = weights['W_b']
        self.v_b: np.ndarray = weights['V_b']
        self.zeta = 0.0
        if self.inverse is not None:
            self.inverse.reset()
        n, m = self.structure.hidden_dynamics, self.structure.hidden_compensator
        self._psi_a = np.ones(n + 1)
        self._psi_b = np.ones(m + 1)
        self._z_b = np.zeros(m)
        self._y1 = np.ones(3)
        self._y2 = np.ones(5)

    @property
    def adapts(self) -> bool:
        return self.law is not Law.PD

    @property
    def compensates(self) -> bool:
        return self.law is Law.ADAPTIVE_NN

    def norms(self) -> Dict[str, Optional[float]]:
        """||V_a||, ||V_b||, ||W_b|| (Frobenius) and zeta; None for a law without them."""
        if not self.adapts:
            return {'norm_Va': None, 'norm_Vb': None, 'norm_Wb': None, 'zeta': None}
        return {'norm_Va': float(np.linalg.norm(self.v_a)),
                'norm_Vb': float(np.linalg.norm(self.v_b)),
                'norm_Wb': float(np.linalg.norm(self.w_b)), 'zeta': float(self.zeta)}

    def weights_finite(self) -> bool:
        return bool(np.isfinite(self.v_a).all() and np.isfinite(self.v_b).all()
                    and np.isfinite(self.w_b).all() and math.isfinite(self.zeta)
                    and (self.inverse is None or self.inverse.finite()))

    def step(self, y1: float, y2: float, ref: ReferenceSample, dt: float,
             r_inverse: Optional[float] = None) -> ControlOutput:
        """Compute u from the state sampled now, then advance the weight laws by dt.

        ``r_inverse``: the filtered error the inverse's update learns from, if not r itself.
        """
        g = self.gains
        e1 = y1 - ref.position
        e2 = y2 - ref.velocity
        r = g.k * e1 + e2                                                   # (7)
        y_d = -ref.acceleration + g.k * e2                                  # (8)
        if not self.adapts:
            u = -y_d - g.feedback_gain * r
            if self.command_range is None:
                return ControlOutput(u, e1, e2, r, u, 0.0, 0.0, 0.0)
            u_sat, sigma = saturation(u, *self.command_range)
            return ControlOutput(u_sat, e1, e2, r, u, 0.0, 0.0, 0.0, sigma)

        # NN1: g_hat = V_a^T Psi(W_a^T Y1)
        y_in1 = self._y1
        y_in1[0] = y1
        y_in1[1] = y2
        psi_a = self._psi_a
        hidden_a = psi_a[:-1]                       # a view: Psi's hidden units, set in place
        np.dot(y_in1, self.w_a, out=hidden_a)
        sigmoid(hidden_a, out=hidden_a)
        g_hat = float(np.dot(self.v_a, psi_a))
        u_dc = -g_hat - y_d - g.feedback_gain * r                           # (13)

        # NN2 input and output
        v_b, w_b = self.v_b, self.w_b
        norm_wb = math.sqrt(float(np.vdot(w_b, w_b)))
        norm_vb = math.sqrt(float(np.dot(v_b, v_b)))
        scaled_r, norms_b = r / g.alpha, norm_wb + norm_vb
        y_in2 = self._y2
        y_in2[0] = u_dc
        y_in2[1] = scaled_r
        y_in2[2] = g.xi
        y_in2[3] = norms_b
        z_b = np.dot(y_in2, w_b, out=self._z_b)
        psi_b = self._psi_b
        s_b = sigmoid(z_b, out=psi_b[:-1])
        u_dl = float(np.dot(v_b, psi_b)) if self.compensates else 0.0      # (16)

        # robust term
        norm_y2 = math.sqrt(u_dc * u_dc + scaled_r * scaled_r + g.xi * g.xi
                            + norms_b * norms_b + 1.0)                      # ||Y2||
        p = 1.0 + norm_y2 + norm_wb * norm_y2 + norm_vb * norm_y2         # (20)
        th = math.tanh(r * p / g.alpha)
        u_dr = -self.zeta * p * th                                          # (22)
        if self.inverse is not None:
            # adaptive inverse: the desired actuator output u_dc + u_dr goes through the inverse
            # of the estimated dead-zone; u_dl is what that adds, so that (10) still holds
            v_desired = u_dc + u_dr
            shaping = g.inverse
            u_dl = v_desired - self.inverse.command(v_desired, shaping, dt)
        u = u_dc - u_dl + u_dr                                              # (10)
        sigma = 1.0
        if self.command_range is not None:
            u, sigma = saturation(u, *self.command_range)
        # the adaptations learn from r sigma, the part of the command the valve passes
        # (anti-windup; r itself when nothing is clipped, so the unlimited law is unchanged)
        r_a = r if sigma == 1.0 else r * sigma
        v_hat = math.nan
        if self.inverse is not None:
            v_hat = self.inverse.output_estimate(u)         # before the update, as u was made
            self.inverse.update(r_a if r_inverse is None else r_inverse * sigma, shaping, dt)

        # weight laws, forward Euler over dt: w += dt gamma (r (...) - I w), written as
        # w (1 - dt gamma I) + dt gamma r (...) to spend fewer array operations
        self.v_a *= 1.0 - dt * g.rate_va * g.leak_va                       # (14)
        self.v_a += (dt * g.rate_va * r_a) * psi_a
        if self.compensates:
            ds = s_b * (1.0 - s_b)                  # Psi_b' = [diag(ds); 0]
            grad_wb = v_b[:-1] * ds                 # V_b^T Psi_b', from V_b before (17)
            step_vb = dt * g.rate_vb * r_a
            v_b *= 1.0 - dt * g.rate_vb * g.leak_vb                        # (17)
            v_b += step_vb * psi_b
            v_b[:-1] -= step_vb * (ds * z_b)        # - Psi_b' W_b^T Y2
            w_b *= 1.0 - dt * g.rate_wb * g.leak_wb                        # (18)
            w_b += ((dt * g.rate_wb * r_a) * y_in2)[:, None] * grad_wb     # Y2 V_b^T Psi_b'
        self.zeta += dt * g.rate_zeta * (r_a * p * th - g.leak_zeta * self.zeta)  # (23)
        if self.zeta > self.zeta_max:                   # projection onto the prior bound
            self.zeta = self.zeta_max
        return ControlOutput(u, e1, e2, r, u_dc, u_dl, u_dr, g_hat, sigma, v_hat)


class OracleInverse:
    """``nn_no_compensator`` followed by the exact inverse of the true dead-zone.

    docs/design.md §4.5.

    An upper bound on what any compensator can give, not a competitor: it reads the
    plant's secret.
    """

    def __init__(self, controller: AdaptiveController, deadzone: DeadZone) -> None:
        if controller.law is not Law.NN_NO_COMPENSATOR:
            raise ValueError('the oracle wraps the nn_no_compensator law')
        self.controller = controller
        self.deadzone = deadzone
        # with a command limit U the wrapped law is limited to the outputs [D(-U), D(U)] the
        # valve can reach, so that its anti-windup sees what the limit does to the output
        self.command_range = controller.command_range
        if self.command_range is not None:
            controller.command_range = (deadzone.output(self.command_range[0]),
                                        deadzone.output(self.command_range[1]))

    def norms(self) -> Dict[str, Optional[float]]:
        return self.controller.norms()

    def step(self, y1: float, y2: float, ref: ReferenceSample, dt: float) -> ControlOutput:
        out = self.controller.step(y1, y2, ref, dt)
        u = self.deadzone.inverse(out.u)
        if self.command_range is not None:          # only rounding can put it beyond the limit
            u = min(max(u, self.command_range[0]), self.command_range[1])
        return out._replace(u=u, u_dl=out.u - u, v_hat=self.deadzone.output(u))
