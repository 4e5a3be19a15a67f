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

"""Many closed loops at once over a leading batch axis, bit-identical to ``simulate``.

For ``adaptive_inverse`` on the normalized plant, with the exact sensor, the measured velocity
and no command limit (the random dead-zones of the study and the sweep). Every operation is the
scalar step's, in the same order, on arrays of B runs: products and sums elementwise, every dot
product through stacked ``np.matmul`` (the BLAS routine of ``np.dot``), and ``sin``, ``cos``,
``tanh`` per element with ``math`` (numpy's differ in the last bit on some inputs). So each run's
trace and metrics equal its scalar ``simulate`` bit for bit (a test holds them so).
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence

import numpy as np

from .control_law import AdaptiveController, Law
from .metrics import compute_metrics
from .model import NormalizedPlant, substeps
from .observer import StateEstimatingController
from .reference import Reference
from .sensor import SensorModel
from .simulation import (DIVERGENCE_LIMIT, PlantSetup, SimulationResult, control_instant,
                         period_ns)

BATCH_KEYS = ('t', 'e1', 'u', 'v', 'u_dl')     # what the metrics and the compensation use


def batchable(setup: PlantSetup, controller) -> bool:
    """Whether ``simulate_batch`` can run this loop: adaptive_inverse, normalized, exact sensor."""
    law = controller.law if isinstance(controller, StateEstimatingController) else None
    return (isinstance(controller, StateEstimatingController) and controller.observer is None
            and isinstance(law, AdaptiveController) and law.law is Law.ADAPTIVE_INVERSE
            and law.command_range is None and isinstance(setup.plant, NormalizedPlant)
            and setup.sensor == SensorModel())


def batch_compatible(setups: Sequence[PlantSetup], controllers: Sequence,
                     control_rate: float) -> bool:
    """Whether ``simulate_batch`` can run these loops together: each batchable, one RK4 step."""
    dt = period_ns(control_rate) / 1e9
    return all(batchable(s, c) for s, c in zip(setups, controllers)) and \
        len({substeps(dt, s.integration_step) for s in setups}) == 1 and \
        len({c.law.structure.hidden_dynamics for c in controllers}) == 1


def _math(function, x: np.ndarray) -> np.ndarray:
    """``function`` (of ``math``) per element: numpy's own differs in the last bit."""
    return np.fromiter(map(function, x.tolist()), float, x.size)


def _dot_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row by row dot products of (B, k) with (B, k): np.dot's routine, per run."""
    return np.matmul(a[:, None, :], b[:, :, None])[:, 0, 0]


def _column(values: List[float]) -> np.ndarray:
    return np.array(values, dtype=float)


def simulate_batch(setups: Sequence[PlantSetup], controllers: Sequence, references:
                   Sequence[Reference], control_rate: float, duration: float,
                   divergence_limit: float = DIVERGENCE_LIMIT) -> List[SimulationResult]:
    """Run B closed loops together: per run the result ``simulate`` gives.

    Each loop must be ``batchable`` and all must share the network sizes and the RK4 step. The
    traces hold BATCH_KEYS only (what the metrics use), the adaptive state is not sampled.
    """
    if not batch_compatible(setups, controllers, control_rate):
        raise ValueError('simulate_batch runs adaptive_inverse on the normalized plant, exact '
                         'sensor, no command limit, one RK4 step and network size')
    laws: List[AdaptiveController] = [c.law for c in controllers]
    period = period_ns(control_rate)
    dt = period / 1e9
    steps = int(round(duration * 1e9 / period))
    n = substeps(dt, setups[0].integration_step)
    h = dt / n
    batch = len(setups)

    def each(get) -> np.ndarray:
        return _column([get(i) for i in range(batch)])
    gains = [law.gains for law in laws]
    k, fb, alpha, xi = (each(lambda i, a=a: getattr(gains[i], a))
                        for a in ('k', 'feedback_gain', 'alpha', 'xi'))
    rate_va, leak_va, rate_zeta, leak_zeta = (
        each(lambda i, a=a: getattr(gains[i], a))
        for a in ('rate_va', 'leak_va', 'rate_zeta', 'leak_zeta'))
    rate_b, rate_q, smoothing, tau, r_n = (
        each(lambda i, a=a: getattr(gains[i].inverse, a))
        for a in ('rate_breakpoint', 'rate_slope', 'smoothing', 'branch_filter',
                  'normalization'))
    margin = each(lambda i: laws[i].inverse.bounds.update_margin)
    zeta_max = each(lambda i: laws[i].zeta_max)
    plants: List[NormalizedPlant] = [s.plant for s in setups]
    b0, d1, d2 = (each(lambda i, a=a: getattr(plants[i], a)) for a in ('b0', 'd1', 'd2'))
    amp = each(lambda i: plants[i].disturbance.amplitude)
    freq = each(lambda i: plants[i].disturbance.frequency)
    zones = [s.actuator.deadzone for s in setups]
    lower, upper, s_low, s_up = (each(lambda i, a=a: getattr(zones[i], a))
                                 for a in ('lower', 'upper', 'slope_lower', 'slope_upper'))
    limit = each(lambda i: setups[i].actuator.limit if setups[i].actuator.has_limit
                 else math.inf)
    w_a = np.stack([law.w_a for law in laws])
    v_a = np.stack([law.v_a for law in laws]).copy()
    w_b = np.stack([law.w_b for law in laws])
    v_b = np.stack([law.v_b for law in laws])
    zeta = each(lambda i: laws[i].zeta)
    phi = np.stack([law.inverse.phi for law in laws]).copy()
    phi_low = np.stack([law.inverse._low for law in laws])
    phi_high = np.stack([law.inverse._high for law in laws])
    v_filtered = each(lambda i: laws[i].inverse.v_filtered)
    blend = each(lambda i: laws[i].inverse.blend)
    y1 = each(lambda i: setups[i].initial_state[0])
    y2 = each(lambda i: setups[i].initial_state[1])
    filter_gain = np.minimum(dt / tau, 1.0)
    # W_b and V_b do not adapt under adaptive_inverse: their norms are the same every step
    norm_wb = np.sqrt(_dot_rows(w_b.reshape(batch, -1), w_b.reshape(batch, -1)))
    norm_vb = np.sqrt(_dot_rows(v_b, v_b))
    norms_b = norm_wb + norm_vb
    trace = {key: np.zeros((steps, batch)) for key in BATCH_KEYS}
    done = np.full(batch, steps)
    diverged_at: List[Optional[float]] = [None] * batch
    alive = np.ones(batch, dtype=bool)
    same_reference = all(r == references[0] for r in references)
    y_in1 = np.ones((batch, 3))
    psi_a = np.ones((batch, w_a.shape[2] + 1))
    psi = np.zeros((batch, 4))
    with np.errstate(over='ignore', invalid='ignore', divide='ignore'):
        for step in range(steps):
            t = control_instant(step, period)
            if same_reference:
                sample = references[0].sample(t)
                pos, vel, acc = (np.full(batch, x) for x in sample)
            else:
                samples = [ref.sample(t) for ref in references]
                pos, vel, acc = (_column([s[j] for s in samples]) for j in range(3))
            e1 = y1 - pos                                                   # the law's view
            e2 = y2 - vel
            r = k * e1 + e2
            y_d = -acc + k * e2
            y_in1[:, 0] = y1
            y_in1[:, 1] = y2
            hidden = np.matmul(y_in1[:, None, :], w_a)[:, 0, :]
            np.negative(hidden, out=hidden)
            np.exp(hidden, out=hidden)
            hidden += 1.0
            np.reciprocal(hidden, out=hidden)
            psi_a[:, :-1] = hidden
            g_hat = _dot_rows(v_a, psi_a)
            u_dc = -g_hat - y_d - fb * r
            scaled_r = r / alpha
            norm_y2 = np.sqrt(u_dc * u_dc + scaled_r * scaled_r + xi * xi
                              + norms_b * norms_b + 1.0)
            p = 1.0 + norm_y2 + norm_wb * norm_y2 + norm_vb * norm_y2
            th = _math(math.tanh, r * p / alpha)
            u_dr = -zeta * p * th
            v_desired = u_dc + u_dr
            v_filtered += filter_gain * (v_desired - v_filtered)
            s = 0.5 * (1.0 + _math(math.tanh, v_filtered / smoothing))
            blend = s
            psi[:, 0], psi[:, 1], psi[:, 2], psi[:, 3] = s, s * v_desired, 1.0 - s, \
                (1.0 - s) * v_desired
            u_dl = v_desired - _dot_rows(phi, psi)
            u = u_dc - u_dl + u_dr
            clipped = np.minimum(np.maximum(u, -limit), limit)
            v = np.where(clipped <= lower, s_low * (clipped - lower),
                         np.where(clipped >= upper, s_up * (clipped - upper), 0.0))
            row = (y1, y2, pos, vel, y1 - pos, u, v, r, u_dc, u_dl, u_dr, g_hat)
            ok = np.ones(batch, dtype=bool) if math.isfinite(t) and abs(t) < divergence_limit \
                else np.zeros(batch, dtype=bool)
            for x in row:
                ok &= np.isfinite(x) & (np.abs(x) < divergence_limit)
            for i in np.nonzero(alive & ~ok)[0]:
                diverged_at[i] = t
                done[i] = step
            alive &= ok
            trace['t'][step] = t
            trace['e1'][step] = y1 - pos
            trace['u'][step] = u
            trace['v'][step] = v
            trace['u_dl'][step] = u_dl
            learn = ~((margin > 0.0) & (margin < blend) & (blend < 1.0 - margin))
            scale = dt * r / (1.0 + (r / r_n) ** 2)
            step_b, step_q = scale * rate_b, scale * rate_q
            new_phi = phi.copy()
            new_phi[:, 0] -= step_b * psi[:, 0]
            new_phi[:, 1] -= step_q * psi[:, 1]
            new_phi[:, 2] -= step_b * psi[:, 2]
            new_phi[:, 3] -= step_q * psi[:, 3]
            np.clip(new_phi, phi_low, phi_high, out=new_phi)
            phi = np.where(learn[:, None], new_phi, phi)
            v_a *= (1.0 - dt * rate_va * leak_va)[:, None]
            v_a += (dt * rate_va * r)[:, None] * psi_a
            zeta = zeta + dt * rate_zeta * (r * p * th - leak_zeta * zeta)
            zeta = np.where(zeta > zeta_max, zeta_max, zeta)
            for i in range(n):
                y1, y2 = _rk4(y1, y2, v, t + i * h, h, d1, d2, b0, amp, freq)
    results = []
    for i in range(batch):
        m = int(done[i])
        run_trace = {key: np.ascontiguousarray(trace[key][:m, i]) for key in BATCH_KEYS}
        with np.errstate(over='ignore', invalid='ignore'):   # a diverged run went on
            norms = {'norm_Va': float(np.linalg.norm(v_a[i])),
                     'norm_Vb': float(np.linalg.norm(v_b[i])),
                     'norm_Wb': float(np.linalg.norm(w_b[i])), 'zeta': float(zeta[i])}
        at = diverged_at[i]
        if at is None and any(not (math.isfinite(x) and x < divergence_limit)
                              for x in norms.values()):
            at = control_instant(m, period)
        metrics = compute_metrics(run_trace['t'], run_trace['e1'], run_trace['u'],
                                  run_trace['v'], norms if at is None else None, at)
        results.append(SimulationResult(run_trace, metrics))
    return results


def _acceleration(y1, y2, v, t, d1, d2, b0, amp, freq) -> np.ndarray:
    """The normalized plant's theta'' per run, as NormalizedPlant.acceleration computes it."""
    wave = np.full(freq.size, math.cos(freq[0] * t)) if (freq == freq[0]).all() \
        else _math(math.cos, freq * t)
    disturbance = np.where(amp == 0.0, 0.0, amp * _math(math.sin, y1 + y2) * wave)
    return d1 * y1 + d2 * y2 + b0 * v + disturbance


def _rk4(y1, y2, v, t, h, d1, d2, b0, amp, freq):
    """One classical RK4 step per run, as model.rk4_step."""
    k1p, k1v = y2, _acceleration(y1, y2, v, t, d1, d2, b0, amp, freq)
    k2p = y2 + 0.5 * h * k1v
    k2v = _acceleration(y1 + 0.5 * h * k1p, y2 + 0.5 * h * k1v, v, t + 0.5 * h, d1, d2, b0,
                        amp, freq)
    k3p = y2 + 0.5 * h * k2v
    k3v = _acceleration(y1 + 0.5 * h * k2p, y2 + 0.5 * h * k2v, v, t + 0.5 * h, d1, d2, b0,
                        amp, freq)
    k4p = y2 + h * k3v
    k4v = _acceleration(y1 + h * k3p, y2 + h * k3v, v, t + h, d1, d2, b0, amp, freq)
    return (y1 + h / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p),
            y2 + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v))
