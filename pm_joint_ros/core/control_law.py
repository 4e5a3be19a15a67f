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

import copy
import math
from dataclasses import dataclass
from enum import Enum
from operator import attrgetter
from typing import Any, Dict, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .deadzone import DeadZone
from .deadzone_inverse import AdaptiveDeadZoneInverse, InverseBounds, InverseGains
from .network import sigmoid
from .operations import ONE_RUN, Ops, Runs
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
    def inverse_gains(self) -> InverseGains:
        """The gains of the adaptive dead-zone inverse."""
        return InverseGains(rate_breakpoint=self.rate_breakpoint, rate_slope=self.rate_slope,
                            smoothing=self.inverse_smoothing, branch_filter=self.branch_filter,
                            normalization=self.inverse_normalization)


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
    # inverse with I_zeta = 0.01. In steady state zeta's gradient is tiny, so the loop runs on
    # the zeta the saturated start leaves, which I_zeta = 0.05 leaks away
    # (docs/actuator_sensor.md §2.3)
    'inverse_valve': Gains(alpha=0.12, leak_zeta=0.01),
    # for adaptive_inverse on an encoder without a velocity sensor (velocity_source: observer):
    # inverse_valve with a slower branch choice, tau = 0.2 s (the branch switch amplifies the
    # observer's quantization noise in the desired output while it crosses 0); with
    # I_zeta = 0.05 zeta leaks away and the loop drifts into chatter (docs/actuator_sensor.md §3)
    'inverse_observer': Gains(alpha=0.12, leak_zeta=0.01, branch_filter=0.2),
}


class Weights(NamedTuple):
    """The weights of NN1 and NN2."""

    w_a: np.ndarray      # W_a, 3 x n: NN1's input weights (held)
    v_a: np.ndarray      # V_a, n + 1: NN1's output weights (14)
    w_b: np.ndarray      # W_b, 5 x m: NN2's input weights (18)
    v_b: np.ndarray      # V_b, m + 1: NN2's output weights (17)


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

    def initial_weights(self) -> Weights:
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
        return Weights(w_a, np.full(n + 1, self.initial_output_weight),
                       w_b, np.full(m + 1, self.initial_output_weight))


class ControlOutput(NamedTuple):
    """One control step: the command and the terms that make it up.

    ``u`` is the published command, within the command limit. ``sigma = u / u_wanted`` is the
    fraction of the law's unclipped command (10) that is published (1 when not clipped); when it
    is below 1, (10) holds for ``u / sigma``. ``v_hat``: the output the law expects the
    actuator to give for ``u``; NaN means ``(u_dc + u_dr) sigma`` (the intended output, clipped).
    For B runs (``ControlLaw.stacked``) each field is an array of B values or one float for all.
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
    va_max: float = parameter(0.0, "Bound of NN1's output weights ||V_a||: on the ball the "
                              "update (14)'s outward part is removed (projection, Lavretsky and "
                              'Wise 2013, ch. 11); 0 means none (the paper)', low=0.0, high=1e6)

    def __post_init__(self) -> None:
        check_fields(self)

    @property
    def command_range(self) -> Optional[Tuple[float, float]]:
        """(-U, U) for a command limit U > 0; None without one."""
        return (-self.command_limit, self.command_limit) if self.command_limit > 0.0 else None


class StepCoefficients(NamedTuple):
    """The gains as the step uses them for one period dt (arrays of B runs for ``Runs``)."""

    k: Any
    feedback_gain: Any
    alpha: Any
    xi: Any
    xi_squared: Any
    leak_zeta: Any
    decay_va: Any                # 1 - dt gamma I of (14), (17), (18)
    decay_vb: Any
    decay_wb: Any
    dt_va: Any                   # dt gamma of (14), (17), (18), (23)
    dt_vb: Any
    dt_wb: Any
    dt_zeta: Any
    inverse_gains: Any           # InverseGains (a tuple of them for Runs)
    dt: float


def step_coefficients(gains: Any, dt: float, ops: Ops = ONE_RUN) -> StepCoefficients:
    """``StepCoefficients`` of one run's ``Gains`` (of each run's, for ``Runs``)."""
    k, feedback_gain, alpha, xi, rate_va, rate_vb, rate_wb, rate_zeta, leak_va, leak_vb, \
        leak_wb, leak_zeta = (ops.gather(gains, attrgetter(name)) for name in (
            'k', 'feedback_gain', 'alpha', 'xi', 'rate_va', 'rate_vb', 'rate_wb', 'rate_zeta',
            'leak_va', 'leak_vb', 'leak_wb', 'leak_zeta'))
    # the weight laws' factors, w += dt gamma (r (...) - I w) being
    # w (1 - dt gamma I) + dt gamma r (...)
    return StepCoefficients(
        k, feedback_gain, alpha, xi, xi * xi, leak_zeta,
        ops.per_run(1.0 - dt * rate_va * leak_va), ops.per_run(1.0 - dt * rate_vb * leak_vb),
        ops.per_run(ops.per_run(1.0 - dt * rate_wb * leak_wb)),
        dt * rate_va, dt * rate_vb, dt * rate_wb, dt * rate_zeta,
        ops.each_run(attrgetter('inverse_gains'), gains), dt)


NORM_NAMES = ('norm_Va', 'norm_Vb', 'norm_Wb', 'zeta')
TINY = 1e-300   # a divisor's floor where the quotient is not used


def stacked_bound(ops: Runs, bounds: Sequence[Optional[float]]) -> Any:
    """Each run's bound (inf for none) as one array; None if no run has one."""
    values = ops.gather(bounds, lambda bound: math.inf if bound is None else bound)
    return values if np.isfinite(values).any() else None


class LawSnapshot(NamedTuple):
    """A law's adaptive state at one instant (``ControlLaw.snapshot``)."""

    w_a: np.ndarray
    v_a: np.ndarray
    w_b: np.ndarray
    v_b: np.ndarray
    zeta: Any
    inverse_estimate: Optional[np.ndarray]   # phi of the dead-zone inverse, None without one


class ControlLaw:
    """A control law of ``Law`` (the paper's or an ablation) with its adaptive state.

    One run's (``ops`` ``ONE_RUN``: the nodes, ``simulate``), or B runs' of one law and network
    size over a leading axis (``stacked``: ``batch.simulate_batch``); the step is the same code.
    """

    def __init__(self, gains: Gains = PRESETS['default'],
                 structure: NetworkStructure = NetworkStructure(),
                 law: Law = Law.ADAPTIVE_NN,
                 inverse_bounds: InverseBounds = InverseBounds(),
                 limits: LawLimits = LawLimits(),
                 command_range: Optional[Tuple[float, float]] = None) -> None:
        """``command_range``: where the command is clipped, if not ``limits``' (-U, U)."""
        self.ops: Ops = ONE_RUN
        self.gains = gains
        self.structure: Any = structure
        self.kind = Law(law)
        self.adapts = self.kind is not Law.PD               # weights and zeta (all but pd)
        self.compensates = self.kind is Law.ADAPTIVE_NN     # NN2 learns and compensates
        # held: the step commands from the weights as they are and adapts nothing (while the
        # command reaches no plant: closed_loop_watch.py)
        self.held = False
        self.limits = limits
        self.zeta_max: Any = limits.zeta_max if limits.zeta_max > 0.0 else None
        self.va_max: Any = limits.va_max if limits.va_max > 0.0 else None
        self.command_range: Any = command_range or limits.command_range
        self.deadzone_inverse = AdaptiveDeadZoneInverse(inverse_bounds) \
            if self.kind is Law.ADAPTIVE_INVERSE else None
        # D_hat(u) for the observer; the batch leaves it out where no observer needs it
        self.estimate_output = True
        self.reset()

    @classmethod
    def stacked(cls, laws: Sequence[ControlLaw], estimate_output: bool = True) -> ControlLaw:
        """B laws of one law and network size as one, their state as it is now."""
        first = laws[0]
        if any(c.kind is not first.kind or c.structure.hidden_dynamics !=
               first.structure.hidden_dynamics or c.structure.hidden_compensator !=
               first.structure.hidden_compensator for c in laws):
            raise ValueError('a batch has one law and one network size')
        batch = cls.__new__(cls)
        batch.ops = ops = Runs(len(laws))
        batch.gains = tuple(c.gains for c in laws)
        batch.structure = tuple(c.structure for c in laws)
        batch.kind, batch.limits = first.kind, tuple(c.limits for c in laws)
        batch.adapts, batch.compensates = first.adapts, first.compensates
        batch.held = first.held
        batch.zeta_max = stacked_bound(ops, [c.zeta_max for c in laws])
        batch.va_max = stacked_bound(ops, [c.va_max for c in laws])
        batch.command_range = ops.ranges([c.command_range for c in laws])
        batch.deadzone_inverse = None if first.deadzone_inverse is None else \
            AdaptiveDeadZoneInverse.stacked([c.deadzone_inverse for c in laws])
        batch.estimate_output = estimate_output
        for name in ('w_a', 'v_a', 'w_b', 'v_b', 'zeta'):
            setattr(batch, name, ops.gather(laws, attrgetter(name)))
        batch._allocate()
        return batch

    def reset(self) -> None:
        """Put every adaptive weight, zeta and the inverse's estimate back to their start."""
        self.w_a, self.v_a, self.w_b, self.v_b = self.ops.gather(
            self.structure, NetworkStructure.initial_weights)
        self.zeta = self.ops.zeros()
        if self.deadzone_inverse is not None:
            self.deadzone_inverse.reset()
        self._allocate()

    def snapshot(self) -> LawSnapshot:
        """A copy of the adaptive state: the weights, zeta and the inverse's estimate."""
        inverse = self.deadzone_inverse
        return LawSnapshot(*(copy.copy(getattr(self, name)) for name in LawSnapshot._fields[:-1]),
                           None if inverse is None else copy.copy(inverse.phi))

    def restore(self, snapshot: LawSnapshot) -> None:
        """Back to a snapshot's adaptive state; the inverse's branch filter from its start."""
        self.reset()
        self.w_a, self.v_a, self.w_b, self.v_b, self.zeta = (copy.copy(x) for x in snapshot[:5])
        if self.deadzone_inverse is not None:
            self.deadzone_inverse.phi = copy.copy(snapshot.inverse_estimate)

    def _allocate(self) -> None:
        """The step's work arrays; NN2's norms are recomputed (it is held without NN2)."""
        ops = self.ops
        n, m = self.v_a.shape[-1] - 1, self.v_b.shape[-1] - 1
        self._hidden_a = ops.array(n)
        self._psi_a = ops.array(n + 1, fill=1.0)
        self._psi_b = ops.array(m + 1, fill=1.0)
        self._z_b = ops.array(m)
        self._y1 = ops.array(3, fill=1.0)
        self._y2 = ops.array(5, fill=1.0)
        self._held_nn2_norms: Optional[Tuple[Any, Any]] = None

    @property
    def gains(self) -> Any:
        """The law's Gains, a tuple of each run's for ``Runs``; may be replaced while running."""
        return self._gains

    @gains.setter
    def gains(self, gains: Any) -> None:
        self._gains = gains
        self._coefficients: Optional[StepCoefficients] = None

    def coefficients(self, dt: float) -> StepCoefficients:
        """The gains as the step uses them for a period dt, formed again when either changes."""
        c = self._coefficients
        if c is None or c.dt != dt:
            c = self._coefficients = step_coefficients(self._gains, dt, self.ops)
        return c

    def norms(self) -> Any:
        """||V_a||, ||V_b||, ||W_b|| (Frobenius) and zeta, None for a law without them.

        A dict for one run; for B runs a list of B dicts.
        """
        if not self.adapts:
            return self.ops.each_run(lambda _: dict.fromkeys(NORM_NAMES), self.zeta)
        return self.ops.each_run(
            lambda v_a, v_b, w_b, zeta: dict(zip(NORM_NAMES, (
                float(np.linalg.norm(v_a)), float(np.linalg.norm(v_b)),
                float(np.linalg.norm(w_b)), float(zeta)))),
            self.v_a, self.v_b, self.w_b, self.zeta)

    def weights_finite(self) -> bool:
        return bool(np.isfinite(self.v_a).all() and np.isfinite(self.v_b).all()
                    and np.isfinite(self.w_b).all() and np.isfinite(self.zeta).all()
                    and (self.deadzone_inverse is None or self.deadzone_inverse.finite()))

    def _projected_va(self, before: Any) -> Any:
        """V_a after (14), its update's outward part removed on the ball ||V_a|| <= va_max.

        Lavretsky and Wise 2013, ch. 11: where ||V_a|| >= va_max and the update points outward,
        its component along V_a is removed; the Euler step, tangential then, is scaled back onto
        the ball. A run without a bound (inf, B runs) keeps V_a as (14) gave it, bit for bit.
        """
        ops, bound = self.ops, self.va_max
        norm2 = ops.dot(before, before)
        outward = ops.dot(self.v_a - before, before)
        cut = ops.where((norm2 >= bound * bound) & (outward > 0.0),
                        outward / ops.maximum(norm2, TINY), 0.0)
        after = self.v_a - ops.per_run(cut) * before
        after = after * ops.per_run(ops.minimum(bound / ops.maximum(ops.norm(after), TINY), 1.0))
        bounded = bound < math.inf
        return after if ops.every(bounded) else ops.where_rows(bounded, after, self.v_a)

    def _hold_nn2_norms(self) -> Tuple[Any, Any]:
        """||W_b||, ||V_b|| of the held NN2 (no compensator), computed once after a reset."""
        self._held_nn2_norms = self.ops.norm(self.w_b), self.ops.norm(self.v_b)
        return self._held_nn2_norms

    def step(self, y1: Any, y2: Any, ref: ReferenceSample, dt: float,
             r_inverse: Any = None) -> ControlOutput:
        """Compute u from the state sampled now, then advance the weight laws by dt.

        ``r_inverse``: the filtered error the inverse's update learns from, if not r itself.
        """
        ops, c = self.ops, self._coefficients
        if c is None or c.dt != dt:
            c = self.coefficients(dt)
        e1 = y1 - ref.position
        e2 = y2 - ref.velocity
        r = c.k * e1 + e2                                                   # (7)
        y_d = -ref.acceleration + c.k * e2                                  # (8)
        if not self.adapts:
            u = -y_d - c.feedback_gain * r
            if self.command_range is None:
                return ControlOutput(u, e1, e2, r, u, 0.0, 0.0, 0.0)
            u_sat, sigma = ops.saturation(u, *self.command_range)
            return ControlOutput(u_sat, e1, e2, r, u, 0.0, 0.0, 0.0, sigma)

        # NN1: g_hat = V_a^T Psi(W_a^T Y1)
        y_in1, psi_a = self._y1, self._psi_a
        y_in1[..., 0] = y1
        y_in1[..., 1] = y2
        hidden_a = ops.vector_matrix(y_in1, self.w_a, out=self._hidden_a)
        psi_a[..., :-1] = sigmoid(hidden_a, out=hidden_a)     # contiguous, then into Psi
        g_hat = ops.dot(self.v_a, psi_a)
        u_dc = -g_hat - y_d - c.feedback_gain * r                           # (13)

        # NN2 input and output
        if self.compensates:
            norm_wb, norm_vb = ops.norm(self.w_b), ops.norm(self.v_b)
        else:
            norm_wb, norm_vb = self._held_nn2_norms or self._hold_nn2_norms()
        scaled_r, norms_b = r / c.alpha, norm_wb + norm_vb
        u_dl: Any = 0.0
        if self.compensates:
            y_in2, psi_b = self._y2, self._psi_b
            y_in2[..., 0] = u_dc
            y_in2[..., 1] = scaled_r
            y_in2[..., 2] = c.xi
            y_in2[..., 3] = norms_b
            z_b = ops.vector_matrix(y_in2, self.w_b, out=self._z_b)
            s_b = sigmoid(z_b, out=psi_b[..., :-1])
            u_dl = ops.dot(self.v_b, psi_b)                                 # (16)

        # robust term
        norm_y2 = ops.sqrt(u_dc * u_dc + scaled_r * scaled_r + c.xi_squared
                           + norms_b * norms_b + 1.0)                       # ||Y2||
        p = 1.0 + norm_y2 + norm_wb * norm_y2 + norm_vb * norm_y2         # (20)
        th = ops.tanh(r * p / c.alpha)
        u_dr = -self.zeta * p * th                                          # (22)
        inverse = self.deadzone_inverse
        if inverse is not None:
            # adaptive inverse: the desired actuator output u_dc + u_dr goes through the inverse
            # of the estimated dead-zone; u_dl is what that adds, so that (10) still holds
            v_desired = u_dc + u_dr
            u_dl = v_desired - inverse.command(v_desired, c.inverse_gains, dt)
        u = u_dc - u_dl + u_dr                                              # (10)
        sigma: Any = 1.0
        if self.command_range is not None:
            u, sigma = ops.saturation(u, *self.command_range)
        # the adaptations learn from r sigma, the part of the command the valve passes
        # (anti-windup; r itself when nothing is clipped, so the unlimited law is unchanged)
        r_a = r * sigma
        v_hat: Any = math.nan
        if inverse is not None and self.estimate_output:
            v_hat = inverse.output_estimate(u)          # before the update, as u was made
        if self.held:
            return ControlOutput(u, e1, e2, r, u_dc, u_dl, u_dr, g_hat, sigma, v_hat)
        if inverse is not None:
            inverse.update(r_a if r_inverse is None else r_inverse * sigma, c.inverse_gains, dt)

        # weight laws, forward Euler over dt: w (1 - dt gamma I) + dt gamma r (...)
        v_a_before = None if self.va_max is None else self.v_a.copy()
        self.v_a *= c.decay_va                                              # (14)
        self.v_a += ops.per_run(c.dt_va * r_a) * psi_a
        if v_a_before is not None:
            self.v_a = self._projected_va(v_a_before)
        if self.compensates:
            v_b = self.v_b
            ds = s_b * (1.0 - s_b)                      # Psi_b' = [diag(ds); 0]
            grad_wb = v_b[..., :-1] * ds                # V_b^T Psi_b', from V_b before (17)
            step_vb = ops.per_run(c.dt_vb * r_a)
            v_b *= c.decay_vb                                               # (17)
            v_b += step_vb * psi_b
            v_b[..., :-1] -= step_vb * (ds * z_b)       # - Psi_b' W_b^T Y2
            self.w_b *= c.decay_wb                                          # (18)
            self.w_b += (ops.per_run(c.dt_wb * r_a) * y_in2)[..., :, None] \
                * grad_wb[..., None, :]                 # Y2 V_b^T Psi_b'
        zeta = self.zeta + c.dt_zeta * (r_a * p * th - c.leak_zeta * self.zeta)   # (23)
        # projection onto the prior bound
        self.zeta = zeta if self.zeta_max is None else ops.minimum(zeta, self.zeta_max)
        return ControlOutput(u, e1, e2, r, u_dc, u_dl, u_dr, g_hat, sigma, v_hat)


class OracleInverse:
    """``nn_no_compensator`` followed by the exact inverse of the true dead-zone.

    docs/design.md §4.5. An upper bound on what any compensator can give, not a competitor: it
    reads the plant's secret. With a command limit U the wrapped law is limited to the outputs
    [D(-U), D(U)] the valve can reach, so that its anti-windup sees what the limit does.
    """

    def __init__(self, deadzone: DeadZone, gains: Gains = PRESETS['default'],
                 structure: NetworkStructure = NetworkStructure(),
                 limits: LawLimits = LawLimits()) -> None:
        self.ops: Ops = ONE_RUN
        self.deadzone: Any = deadzone
        self.command_range: Any = limits.command_range
        output_range = None if self.command_range is None else \
            (deadzone.output(self.command_range[0]), deadzone.output(self.command_range[1]))
        self.law = ControlLaw(gains, structure, Law.NN_NO_COMPENSATOR, limits=limits,
                              command_range=output_range)

    @classmethod
    def stacked(cls, oracles: Sequence[OracleInverse], deadzones: Any) -> OracleInverse:
        """B oracles as one; ``deadzones``: their dead-zones as one (``output``, ``inverse``)."""
        batch = cls.__new__(cls)
        batch.ops = Runs(len(oracles))
        batch.deadzone = deadzones
        batch.command_range = batch.ops.ranges([o.command_range for o in oracles])
        batch.law = ControlLaw.stacked([o.law for o in oracles])
        return batch

    def norms(self) -> Any:
        return self.law.norms()

    def reset(self) -> None:
        self.law.reset()

    def coefficients(self, dt: float) -> StepCoefficients:
        return self.law.coefficients(dt)

    def step(self, y1: Any, y2: Any, ref: ReferenceSample, dt: float) -> ControlOutput:
        ops = self.ops
        out = self.law.step(y1, y2, ref, dt)
        u = self.deadzone.inverse(out.u)
        if self.command_range is not None:          # only rounding can put it beyond the limit
            u = ops.minimum(ops.maximum(u, self.command_range[0]), self.command_range[1])
        return out._replace(u=u, u_dl=out.u - u, v_hat=self.deadzone.output(u))
