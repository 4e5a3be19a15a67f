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

"""A measurement probe: one case's closed loop compiled with numba, against the numpy core.

Not the package's implementation, and nothing imports it: it measures whether a compiled step
would be worth adopting. numba is not a dependency of the package; install it aside and run
from the source tree's root:

    .venv/bin/python -m pip install --target /tmp/numba_pkgs numba==0.68.1 llvmlite==0.50.0 \
        --no-deps
    PYTHONPATH=/tmp/numba_pkgs .venv/bin/python tools/compiled_step_probe.py \
        [--runs 50] [--seconds 2] [--sizes 1,50,200,400,1000] [--repeats 5]
        [--out /tmp/compiled_step_probe.json] [--skip-timing] [--skip-compile]

The case: config/case1_deadzone.yaml under the study's controller ``adaptive_inverse:inverse``
with the random dead-zones of ``benchmarks.sweep.random_deadzones``. ``_closed_loop`` (numba
``njit``, no fastmath, no parallel) runs B such loops over every control step in one call,
mirroring ``batch.simulate_batch`` expression for expression (the normalized plant and RK4 of
model.py, the dead-zone, the sine reference, ``ControlLaw.step`` on the adaptive_inverse path,
``AdaptiveDeadZoneInverse.command`` and ``update``, ``operations.dot_last``'s pairwise sum, the
divergence check); every gain and setting comes from the objects the package builds.

It prints Markdown tables and writes JSON (``--out``):

1. bit-identity over ``--runs`` runs: the compiled traces of e1 and u at every step against
   ``simulate_batch``'s and ``simulate()``'s, with tanh as numba has it (libm's, ``math.tanh``)
   and with numpy's own float64 tanh loop called from the compiled code (a function pointer read
   from the ufunc), and against references whose tanh is patched to ``math.tanh`` (in this
   process only); for a run that differs, the first step and quantity that differ. Also whether
   numba's sin, cos, exp and tanh equal numpy's and math's on the arguments that occur, and
   whether the sweep rows of the compiled loop equal ``run_chunk``'s.
2. run-steps per second on one core (one thread), side by side in one run, for each B of
   ``--sizes``: the compiled loop (rows as ``run_chunk`` gives them, and the kernel alone),
   ``run_chunk`` (numpy batched; ``simulate_batch`` of the one run for B = 1) and the scalar
   ``simulate()`` (B = 1).
3. the first call's compile time in fresh processes (an empty cache, then ``cache=True`` warm)
   and numba's import time.
"""
import argparse
import contextlib
import ctypes
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from pm_joint_ros.benchmarks.sweep import random_deadzones
from pm_joint_ros.core import operations
from pm_joint_ros.core.batch.simulation import simulate_batch
from pm_joint_ros.core.control_law import ControlLaw, Law
from pm_joint_ros.core.deadzone_inverse import inverse_steps
from pm_joint_ros.core.model import NormalizedPlant, substeps
from pm_joint_ros.core.parameters import build_plant, build_reference
from pm_joint_ros.core.reference import Sine
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.simulation import (DIVERGENCE_LIMIT, period_ns, run_metrics,
                                          SimulationResult, simulate)
from pm_joint_ros.core.study_runs import controller_for
from pm_joint_ros.core.sweep_runs import _sweep_row, run_chunk
from pm_joint_ros.core.uncertainty import UncertaintySet

SCENARIO = 'case1_deadzone'
CONTROLLER = 'adaptive_inverse:inverse'
DEFAULT_OUT = '/tmp/compiled_step_probe.json'
NPY_DOUBLE = np.dtype(np.float64).num

# per-run constants of the loop: columns of one (B, NCONST) array
(D1, D2, B0, DIST_AMP, DIST_FREQ, DZ_LOWER, DZ_UPPER, DZ_SLOPE_LOWER, DZ_SLOPE_UPPER, K_GAIN,
 FEEDBACK, ALPHA, XI_SQUARED, NORM_WB, NORM_VB, DECAY_VA, DT_VA, DT_ZETA, LEAK_ZETA,
 FILTER_GAIN, SMOOTHING, NORMALIZATION, NCONST) = range(23)
# what the detail record holds per step and run, in the order a step computes it
DETAIL = ('y1', 'y2', 'e1', 'r', 'g_hat', 'u_dc', 'tanh_arg_robust', 'tanh_robust', 'u_dr',
          'v_filtered', 'tanh_arg_branch', 'tanh_branch', 'u_dl', 'u', 'v', 'zeta', 'phi0',
          'phi1', 'phi2', 'phi3')
# arguments of the libm calls a step makes, per run: the disturbance's sin at the first RK4
# stage (y1 + y2; the other stages' are not recorded) and its cos at the 3 stage times of the
# first substep, the reference's angle (sin and cos), then the n hidden units' exp
ARGS_FIXED = ('sin_state', 'cos_t', 'cos_half', 'cos_full', 'ref_angle')
ARGS_EXP = 5    # len(ARGS_FIXED): where the exp arguments start


# ---------------------------------------------------------------------------------------------
# The compiled loop: plain functions here, jitted by ``compiled`` (numba imported there, after
# NUMBA_CACHE_DIR is set). Each mirrors the numpy code named in its docstring.

def _acceleration(d1, d2, b0, amplitude, y1, y2, v, wave):
    """NormalizedPlant.acceleration; the disturbance as Disturbance.__call__ (wave: its cos)."""
    disturbance = 0.0 if amplitude == 0.0 else amplitude * math.sin(y1 + y2) * wave
    return d1 * y1 + d2 * y2 + b0 * v + disturbance


def _rk4(c, y1, y2, v, h, wave0, wave_half, wave_full):
    """model.rk4_step with the stage times' cosines given."""
    d1, d2, b0, amplitude = c[D1], c[D2], c[B0], c[DIST_AMP]
    k1p, k1v = y2, _acceleration(d1, d2, b0, amplitude, y1, y2, v, wave0)
    k2p = y2 + 0.5 * h * k1v
    k2v = _acceleration(d1, d2, b0, amplitude, y1 + 0.5 * h * k1p, y2 + 0.5 * h * k1v, v,
                        wave_half)
    k3p = y2 + 0.5 * h * k2v
    k3v = _acceleration(d1, d2, b0, amplitude, y1 + 0.5 * h * k2p, y2 + 0.5 * h * k2v, v,
                        wave_half)
    k4p = y2 + h * k3v
    k4v = _acceleration(d1, d2, b0, amplitude, y1 + h * k3p, y2 + h * k3v, v, wave_full)
    return (y1 + h / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p),
            y2 + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v))


def _pairwise(a, n):
    """numpy's DOUBLE_pairwise_sum of a[:n] for n <= 128 (what add.reduce does per row)."""
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[i]
        return res
    r0, r1, r2, r3, r4, r5, r6, r7 = a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
    i = 8
    while i < n - n % 8:
        r0 += a[i]
        r1 += a[i + 1]
        r2 += a[i + 2]
        r3 += a[i + 3]
        r4 += a[i + 4]
        r5 += a[i + 5]
        r6 += a[i + 6]
        r7 += a[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[i]
        i += 1
    return res


def _tanh_into(x, out, n, numpy_tanh, loop, meta):
    """out[:n] = tanh(x[:n]): numpy's float64 loop (``loop``, ``meta``: its call) or libm's."""
    if numpy_tanh:
        meta[0] = x.ctypes.data
        meta[1] = out.ctypes.data
        meta[2] = n
        meta[3] = 8
        meta[4] = 8
        loop(meta.ctypes.data, meta[2:].ctypes.data, meta[3:].ctypes.data, meta[5])
    else:
        for i in range(n):
            out[i] = math.tanh(x[i])


def _closed_loop(steps, period, n_sub, h, limit, ref, const, w_a, v_a, zeta, phi, v_filtered,
                 rates, low, high, dt, one_frequency, y1s, y2s, e1_trace, u_trace, v_trace,
                 udl_trace, done, numpy_tanh, loop, meta, record, detail, args):
    """``simulate_batch`` of B adaptive_inverse loops on the normalized plant, exact sensor.

    The state arrays (w_a, v_a, zeta, phi, v_filtered, y1s, y2s) are advanced in place; the
    traces are (B, steps); ``done[i]`` the steps of run i before it diverged (steps if not).
    ``record``: fill ``detail`` (steps, B, len(DETAIL)) and ``args`` (steps, B, 8 + n).
    """
    batch, n = y1s.shape[0], w_a.shape[2]
    amplitude, w, offset, phase = ref[0], ref[1], ref[2], ref[3]
    psi_a = np.empty((batch, n + 1))
    terms = np.empty(n + 1)
    r_s, p_s, udc_s = np.empty(batch), np.empty(batch), np.empty(batch)
    e1_s, g_s = np.empty(batch), np.empty(batch)
    arg_robust, th_robust = np.empty(batch), np.empty(batch)
    arg_branch, th_branch = np.empty(batch), np.empty(batch)
    vdes_s, udr_s = np.empty(batch), np.empty(batch)
    alive = np.ones(batch, dtype=np.bool_)
    psi = np.empty(4)
    for k in range(steps):
        t = (k * period) / 1e9
        # Sine.sample
        angle = w * t + phase
        s, c = math.sin(angle), math.cos(angle)
        position = amplitude * s + offset
        velocity = amplitude * w * c
        acceleration = -amplitude * w * w * s
        # ControlLaw.step up to the robust term's tanh
        for i in range(batch):
            y1, y2 = y1s[i], y2s[i]
            gains = const[i]
            e1 = y1 - position
            e2 = y2 - velocity
            r = gains[K_GAIN] * e1 + e2                                     # (7)
            y_d = -acceleration + gains[K_GAIN] * e2                        # (8)
            for j in range(n):          # vector_matrix: the terms x_j a_j in order; sigmoid
                hidden = y1 * w_a[i, 0, j] + y2 * w_a[i, 1, j]
                hidden += 1.0 * w_a[i, 2, j]
                psi_a[i, j] = 1.0 / (1.0 + math.exp(-hidden))
                if record:
                    args[k, i, ARGS_EXP + j] = -hidden
            psi_a[i, n] = 1.0
            for j in range(n + 1):
                terms[j] = v_a[i, j] * psi_a[i, j]
            g_hat = 0.0 + _pairwise(terms, n + 1)                           # dot_last
            u_dc = -g_hat - y_d - gains[FEEDBACK] * r                       # (13)
            norm_wb, norm_vb = gains[NORM_WB], gains[NORM_VB]
            scaled_r, norms_b = r / gains[ALPHA], norm_wb + norm_vb
            norm_y2 = math.sqrt(u_dc * u_dc + scaled_r * scaled_r + gains[XI_SQUARED]
                                + norms_b * norms_b + 1.0)
            p = 1.0 + norm_y2 + norm_wb * norm_y2 + norm_vb * norm_y2       # (20)
            arg_robust[i] = r * p / gains[ALPHA]
            r_s[i], p_s[i], udc_s[i], e1_s[i], g_s[i] = r, p, u_dc, e1, g_hat
            if record:
                args[k, i, 4] = angle
        _tanh_into(arg_robust, th_robust, batch, numpy_tanh, loop, meta)
        # u_dr (22), then AdaptiveDeadZoneInverse.command up to its tanh
        for i in range(batch):
            u_dr = -zeta[i] * p_s[i] * th_robust[i]
            v_desired = udc_s[i] + u_dr
            v_filtered[i] = v_filtered[i] + const[i, FILTER_GAIN] * (v_desired - v_filtered[i])
            arg_branch[i] = v_filtered[i] / const[i, SMOOTHING]
            vdes_s[i], udr_s[i] = v_desired, u_dr
        _tanh_into(arg_branch, th_branch, batch, numpy_tanh, loop, meta)
        waves = (0.0, 0.0, 0.0)
        if one_frequency:               # BatchDisturbance: one cos per stage time for all runs
            f0 = const[0, DIST_FREQ]
            waves = (math.cos(f0 * t), math.cos(f0 * (t + 0.5 * h)), math.cos(f0 * (t + h)))
        for i in range(batch):
            gains = const[i]
            blend = 0.5 * (1.0 + th_branch[i])
            v_desired, r, p = vdes_s[i], r_s[i], p_s[i]
            psi[0], psi[1] = blend, blend * v_desired
            psi[2], psi[3] = 1.0 - blend, (1.0 - blend) * v_desired
            for j in range(4):
                terms[j] = phi[i, j] * psi[j]
            command = 0.0 + _pairwise(terms, 4)
            u_dl = v_desired - command
            u = udc_s[i] - u_dl + udr_s[i]                                  # (10)
            # BatchDeadZone.output (no valve limit)
            if u <= gains[DZ_LOWER]:
                v = gains[DZ_SLOPE_LOWER] * (u - gains[DZ_LOWER])
            elif u >= gains[DZ_UPPER]:
                v = gains[DZ_SLOPE_UPPER] * (u - gains[DZ_UPPER])
            else:
                v = 0.0
            y1, y2 = y1s[i], y2s[i]
            e1 = y1 - position
            # within(): t, y1, y2, theta_d, theta_d', e1, u, v, r, u_dc, u_dl, u_dr, g_hat,
            # the measured angle (y1) and sigma (1.0)
            ok = (abs(t) < limit and abs(y1) < limit and abs(y2) < limit
                  and abs(position) < limit and abs(velocity) < limit and abs(e1) < limit
                  and abs(u) < limit and abs(v) < limit and abs(r) < limit
                  and abs(udc_s[i]) < limit and abs(u_dl) < limit and abs(udr_s[i]) < limit
                  and abs(g_s[i]) < limit and abs(1.0) < limit)
            if alive[i] and not ok:
                done[i] = k
                alive[i] = False
            e1_trace[i, k] = e1
            u_trace[i, k] = u
            v_trace[i, k] = v
            udl_trace[i, k] = u_dl
            # AdaptiveDeadZoneInverse.update (r_a = r sigma = r), projection np.clip
            q = r / gains[NORMALIZATION]
            scale = dt * r / (1.0 + q * q)
            for j in range(4):
                x = phi[i, j] - scale * rates[i, j] * psi[j]
                if not x != x:          # _NPY_CLIP: max(x, low), then min(., high); NaN stays
                    x = x if x > low[i, j] else low[i, j]
                    x = x if x < high[i, j] else high[i, j]
                phi[i, j] = x
            # (14): v_a (1 - dt gamma I) + dt gamma r Psi_a
            step_va = gains[DT_VA] * r
            for j in range(n + 1):
                v_a[i, j] = v_a[i, j] * gains[DECAY_VA]
                v_a[i, j] = v_a[i, j] + step_va * psi_a[i, j]
            th = th_robust[i]
            zeta[i] = zeta[i] + gains[DT_ZETA] * (r * p * th - gains[LEAK_ZETA] * zeta[i])
            if record:
                row = detail[k, i]
                row[0], row[1], row[2], row[3], row[4] = y1, y2, e1, r, g_s[i]
                row[5], row[6], row[7], row[8] = udc_s[i], arg_robust[i], th, udr_s[i]
                row[9], row[10], row[11] = v_filtered[i], arg_branch[i], th_branch[i]
                row[12], row[13], row[14], row[15] = u_dl, u, v, zeta[i]
                for j in range(4):
                    row[16 + j] = phi[i, j]
            # model.advance over the hold; a diverged run's plant held at rest
            if not alive[i]:
                v = 0.0
            freq = gains[DIST_FREQ]
            for sub in range(n_sub):
                ts = t + sub * h
                if one_frequency and n_sub == 1:
                    wave0, wave_half, wave_full = waves
                else:
                    wave0 = math.cos(freq * ts)
                    wave_half = math.cos(freq * (ts + 0.5 * h))
                    wave_full = math.cos(freq * (ts + h))
                if record and sub == 0:
                    args[k, i, 0] = y1 + y2
                    args[k, i, 1] = freq * ts
                    args[k, i, 2] = freq * (ts + 0.5 * h)
                    args[k, i, 3] = freq * (ts + h)
                y1, y2 = _rk4(gains, y1, y2, v, h, wave0, wave_half, wave_full)
            if not alive[i]:
                y1, y2 = 0.0, 0.0
            y1s[i], y2s[i] = y1, y2


def _libm(kind, x, out):
    """numba's math.sin (0), cos (1), exp (2), tanh (3) of each x."""
    for i in range(x.shape[0]):
        if kind == 0:
            out[i] = math.sin(x[i])
        elif kind == 1:
            out[i] = math.cos(x[i])
        elif kind == 2:
            out[i] = math.exp(x[i])
        else:
            out[i] = math.tanh(x[i])


JITTED = ('_acceleration', '_rk4', '_pairwise', '_tanh_into', '_closed_loop', '_libm')


def compiled(cache: bool = True) -> Dict[str, Any]:
    """The jitted functions (numba's dispatchers), jitted once per process."""
    import numba
    module = globals()
    for name in JITTED:
        if not isinstance(module[name], numba.core.dispatcher.Dispatcher):
            module[name] = numba.njit(cache=cache, error_model='numpy')(module[name])
    return {name: module[name] for name in JITTED}


# ---------------------------------------------------------------------------------------------
# numpy's own float64 tanh loop, as a C function pointer

class _UFunc(ctypes.Structure):
    """The head of numpy's PyUFuncObject (numpy/ufuncobject.h), up to ``types``."""

    _fields_ = [('ob_refcnt', ctypes.c_ssize_t), ('ob_type', ctypes.c_void_p),
                ('nin', ctypes.c_int), ('nout', ctypes.c_int), ('nargs', ctypes.c_int),
                ('identity', ctypes.c_int), ('functions', ctypes.c_void_p),
                ('data', ctypes.c_void_p), ('ntypes', ctypes.c_int),
                ('reserved1', ctypes.c_int), ('name', ctypes.c_char_p),
                ('types', ctypes.c_void_p)]


LOOP_TYPE = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                             ctypes.c_void_p)


def numpy_loop(ufunc: np.ufunc) -> Tuple[Any, int]:
    """(the ctypes function, its data pointer) of the ufunc's first float64 -> float64 loop."""
    head = _UFunc.from_address(id(ufunc))
    if head.name != ufunc.__name__.encode() or head.ntypes != len(ufunc.types) \
            or (head.nin, head.nout) != (1, 1):
        raise RuntimeError(f'the PyUFuncObject layout of numpy {np.__version__} is not the one '
                           'this probe reads')
    types = bytes((ctypes.c_char * (head.ntypes * head.nargs)).from_address(head.types))
    index = next(i for i in range(head.ntypes) if types[2 * i] == types[2 * i + 1] == NPY_DOUBLE)
    functions = (ctypes.c_void_p * head.ntypes).from_address(head.functions)
    data = (ctypes.c_void_p * head.ntypes).from_address(head.data)
    return LOOP_TYPE(functions[index]), data[index] or 0


# ---------------------------------------------------------------------------------------------
# The loop's inputs, from the objects the package builds

def built(uset: UncertaintySet, run_ids: Sequence[int]) -> Tuple[List, List, List, List]:
    """Each run's (scenario, overrides), setup, controller and reference, as ``rows_of``."""
    drawn = [uset.scenario_of(i) for i in run_ids]
    setups = [build_plant(s.plant) for s, _ in drawn]
    controllers = [controller_for(s, uset.controller, o) for s, o in drawn]
    references = [build_reference(s.controller) for s, _ in drawn]
    return drawn, setups, controllers, references


def _check_case(setup, controller, reference) -> None:
    """Refuse anything this probe's loop does not mirror."""
    law = controller.law
    checks = {
        'normalized plant': isinstance(setup.plant, NormalizedPlant),
        'no valve limit': not setup.actuator.has_limit,
        'exact sensor': setup.sensor.exact,
        'measured velocity, no observer': controller.observer is None
        and controller.intended is None,
        'an adaptive_inverse ControlLaw': isinstance(law, ControlLaw)
        and law.kind is Law.ADAPTIVE_INVERSE and law.adapts and not law.compensates
        and not law.held,
        'no command limit, zeta_max, va_max': law.command_range is None
        and law.zeta_max is None and law.va_max is None,
        'no update margin': not law.deadzone_inverse._holds,
        'a sine reference': isinstance(reference, Sine),
        'at most 127 hidden units': law.structure.hidden_dynamics < 128}
    failed = [name for name, ok in checks.items() if not ok]
    if failed:
        raise ValueError('the probe mirrors only its one case; not: ' + ', '.join(failed))


def loop_inputs(setups: Sequence, controllers: Sequence, references: Sequence,
                control_rate: float, duration: float) -> Dict[str, Any]:
    """The compiled loop's arguments for these built loops (their state as it is now)."""
    for s, c, r in zip(setups, controllers, references):
        _check_case(s, c, r)
    if any(r != references[0] for r in references):
        raise ValueError('the probe runs one reference for all runs')
    period = period_ns(control_rate)
    dt = period / 1e9
    steps = int(round(duration * 1e9 / period))
    max_step = setups[0].integration_step
    n_sub = substeps(dt, max_step)
    if any(substeps(dt, s.integration_step) != n_sub for s in setups):
        raise ValueError('a batch has one substep count')
    batch = len(setups)
    const = np.zeros((batch, NCONST))
    rates, low, high = np.zeros((batch, 4)), np.zeros((batch, 4)), np.zeros((batch, 4))
    for i, (setup, controller) in enumerate(zip(setups, controllers)):
        plant, deadzone, law = setup.plant, setup.actuator.deadzone, controller.law
        inverse = law.deadzone_inverse
        c = law.coefficients(dt)                          # control_law.step_coefficients
        steps_of = inverse_steps(c.inverse_gains, dt)     # deadzone_inverse.inverse_steps
        row = const[i]
        row[D1], row[D2], row[B0] = plant.d1, plant.d2, plant.b0
        row[DIST_AMP], row[DIST_FREQ] = plant.disturbance.amplitude, plant.disturbance.frequency
        row[DZ_LOWER], row[DZ_UPPER] = deadzone.lower, deadzone.upper
        row[DZ_SLOPE_LOWER], row[DZ_SLOPE_UPPER] = deadzone.slope_lower, deadzone.slope_upper
        row[K_GAIN], row[FEEDBACK], row[ALPHA] = c.k, c.feedback_gain, c.alpha
        row[XI_SQUARED], row[LEAK_ZETA] = c.xi_squared, c.leak_zeta
        # NN2 is held (no compensator): its norms once, as _hold_nn2_norms has them
        row[NORM_WB], row[NORM_VB] = law.ops.norm(law.w_b), law.ops.norm(law.v_b)
        row[DECAY_VA], row[DT_VA], row[DT_ZETA] = c.decay_va, c.dt_va, c.dt_zeta
        row[FILTER_GAIN], row[SMOOTHING] = steps_of.filter_gain, steps_of.smoothing
        row[NORMALIZATION] = steps_of.normalization
        rates[i], low[i], high[i] = steps_of.rates, inverse._low, inverse._high
        if steps_of.dt != dt:
            raise ValueError('inverse_steps kept another dt')
    ref = references[0]
    return dict(
        steps=steps, period=period, n_sub=n_sub, h=dt / n_sub, limit=DIVERGENCE_LIMIT,
        ref=np.array([ref.amplitude, ref.frequency, ref.offset, ref.phase]), const=const,
        w_a=np.stack([c.law.w_a for c in controllers]),
        v_a=np.stack([c.law.v_a for c in controllers]),
        zeta=operations.column(c.law.zeta for c in controllers),
        phi=np.stack([c.law.deadzone_inverse.phi for c in controllers]),
        v_filtered=operations.column(c.law.deadzone_inverse.v_filtered for c in controllers),
        rates=rates, low=low, high=high, dt=dt,
        one_frequency=bool((const[:, DIST_FREQ] == const[0, DIST_FREQ]).all()),
        y1s=operations.column(s.initial_state[0] for s in setups),
        y2s=operations.column(s.initial_state[1] for s in setups))


ARG_ORDER = ('steps', 'period', 'n_sub', 'h', 'limit', 'ref', 'const', 'w_a', 'v_a', 'zeta',
             'phi', 'v_filtered', 'rates', 'low', 'high', 'dt', 'one_frequency', 'y1s', 'y2s',
             'e1', 'u', 'v', 'u_dl', 'done', 'numpy_tanh', 'loop', 'meta', 'record', 'detail',
             'args')


class Compiled:
    """The jitted loop with numpy's tanh loop pointer, run on ``loop_inputs``."""

    def __init__(self, cache: bool = True) -> None:
        self.functions = compiled(cache)
        self.loop, self.loop_data = numpy_loop(np.tanh)

    def run(self, inputs: Dict[str, Any], numpy_tanh: bool, record: bool = False
            ) -> Dict[str, Any]:
        """Run the loop on a copy of ``inputs``: the traces, done, final state (and records)."""
        x = {key: value.copy() if isinstance(value, np.ndarray) else value
             for key, value in inputs.items()}
        batch, steps, n = len(x['y1s']), x['steps'], x['w_a'].shape[2]
        for key in ('e1', 'u', 'v', 'u_dl'):
            x[key] = np.zeros((batch, steps))
        x['done'] = np.full(batch, steps, dtype=np.int64)
        x['numpy_tanh'], x['loop'], x['record'] = numpy_tanh, self.loop, record
        x['meta'] = np.zeros(6, dtype=np.uintp)
        x['meta'][5] = self.loop_data
        shape = (steps, batch) if record else (1, 1)
        x['detail'] = np.zeros(shape + (len(DETAIL),))
        x['args'] = np.zeros(shape + (len(ARGS_FIXED) + n,))
        self.functions['_closed_loop'](*(x[key] for key in ARG_ORDER))
        return x


def compiled_results(out: Dict[str, Any], controllers: Sequence) -> List[SimulationResult]:
    """``simulate_batch``'s results from the loop's output (the state put back for norms())."""
    period, steps = out['period'], out['steps']
    times = np.array([(k * period) / 1e9 for k in range(steps)])
    results = []
    for i, controller in enumerate(controllers):
        law = controller.law
        law.v_a = out['v_a'][i].copy()
        law.zeta = float(out['zeta'][i])
        law.deadzone_inverse.phi = out['phi'][i].copy()
        m = int(out['done'][i])
        trace = {'t': times[:m], **{key: out[key][i, :m] for key in ('e1', 'u', 'v', 'u_dl')}}
        diverged_at = None if m == steps else times[m]
        metrics = run_metrics(trace, controller.norms(), diverged_at, m, period,
                              DIVERGENCE_LIMIT)
        results.append(SimulationResult(trace, metrics, {}, 0))
    return results


def compiled_rows(machine: Compiled, uset: UncertaintySet, run_ids: Sequence[int],
                  numpy_tanh: bool) -> List[Dict[str, object]]:
    """The sweep rows of these runs from the compiled loop (as ``run_chunk`` builds them)."""
    drawn, setups, controllers, references = built(uset, run_ids)
    inputs = loop_inputs(setups, controllers, references, drawn[0][0].control_rate,
                         uset.duration)
    results = compiled_results(machine.run(inputs, numpy_tanh), controllers)
    return [_sweep_row(uset, i, d[0], result)
            for i, d, result in zip(run_ids, drawn, results)]


def numpy_batch_rows(uset: UncertaintySet, run_ids: Sequence[int]) -> List[Dict[str, object]]:
    """``rows_of``'s batched branch, for any number of runs (one run too)."""
    drawn, setups, controllers, references = built(uset, run_ids)
    results = simulate_batch(setups, controllers, references, drawn[0][0].control_rate,
                             uset.duration)
    return [_sweep_row(uset, i, d[0], result)
            for i, d, result in zip(run_ids, drawn, results)]


# ---------------------------------------------------------------------------------------------
# References: the numpy core, its tanh as is or patched to math.tanh (in this process only)

def _math_tanh_each(x):
    """math.tanh per element: a float for a float, an array for an array."""
    if isinstance(x, np.ndarray):
        return np.array([math.tanh(value) for value in x.tolist()]).reshape(x.shape)
    return math.tanh(x)


@contextlib.contextmanager
def tanh_as(function: Optional[Callable]) -> Iterator[None]:
    """OneRun.tanh and Runs.tanh replaced by ``function`` (None: numpy's, as shipped)."""
    classes = (operations.OneRun, operations.Runs)
    saved = [vars(cls)['tanh'] for cls in classes]      # the staticmethod objects themselves
    if function is not None:
        for cls in classes:
            cls.tanh = staticmethod(function)
    try:
        yield
    finally:
        for cls, attribute in zip(classes, saved):
            cls.tanh = attribute


class _Recorder:
    """A controller for ``simulate`` that records, per step, what ``DETAIL`` names."""

    def __init__(self, controller) -> None:
        self.controller = controller
        self.rows: List[Tuple[float, ...]] = []
        self.tanh_calls: List[Tuple[float, float]] = []
        law = controller.law
        recorder = self

        class Ops(operations.OneRun):
            @staticmethod
            def tanh(x):
                y = operations.OneRun.tanh(x)
                recorder.tanh_calls.append((x, y))
                return y

        law.ops = law.deadzone_inverse.ops = Ops()

    def step(self, y1, y2, ref, dt):
        out = self.controller.step(y1, y2, ref, dt)
        law = self.controller.law
        inverse = law.deadzone_inverse
        (arg_r, th_r), (arg_b, th_b) = self.tanh_calls[-2:]
        self.rows.append((y1, y2, out.e1, out.r, out.g_hat, out.u_dc, arg_r, th_r, out.u_dr,
                          inverse.v_filtered, arg_b, th_b, out.u_dl, out.u, math.nan,
                          law.zeta, *inverse.phi.tolist()))
        return out

    def norms(self):
        return self.controller.norms()


def reference_detail(uset: UncertaintySet, run_id: int) -> np.ndarray:
    """(steps, len(DETAIL)) of ``simulate()`` on run ``run_id`` (tanh as now patched)."""
    drawn, setups, controllers, references = built(uset, [run_id])
    recorder = _Recorder(controllers[0])
    result = simulate(setups[0], recorder, references[0], drawn[0][0].control_rate,
                      uset.duration)
    detail = np.array(recorder.rows[:len(result.trace['t'])])
    detail[:, DETAIL.index('v')] = result.trace['v']
    return detail


def bits(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64).view(np.int64)


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool((bits(a) == bits(b)).all())


def first_difference(mine: np.ndarray, theirs: np.ndarray) -> Optional[Dict[str, Any]]:
    """The first (step, quantity in DETAIL order) at which two detail records differ."""
    steps = min(len(mine), len(theirs))
    differs = bits(mine[:steps]) != bits(theirs[:steps])
    rows = np.nonzero(differs.any(axis=1))[0]
    if not len(rows):
        return None
    k = int(rows[0])
    j = int(np.nonzero(differs[k])[0][0])
    found = {'step': k, 'quantity': DETAIL[j], 'compiled': float(mine[k, j]),
             'numpy': float(theirs[k, j]),
             'differing_at_that_step': [DETAIL[i] for i in np.nonzero(differs[k])[0]],
             'steps_differing': len(rows), 'last_differing_step': int(rows[-1]),
             'quantities_ever_differing': [DETAIL[i] for i in np.nonzero(differs.any(0))[0]]}
    if DETAIL[j].startswith('tanh_') and not DETAIL[j].startswith('tanh_arg'):
        arg = float(theirs[k, j - 1])
        found.update(tanh_argument=arg, np_tanh=float(np.tanh(arg)), math_tanh=math.tanh(arg),
                     arguments_equal=bool(mine[k, j - 1] == theirs[k, j - 1]))
    return found


def trace_identity(out: Dict[str, Any], results: Sequence[SimulationResult]
                   ) -> Dict[str, Any]:
    """How many runs' e1 and u traces equal the reference's bit for bit, and the first step."""
    equal, first = 0, []
    for i, result in enumerate(results):
        m = int(out['done'][i])
        mine = {key: out[key][i, :m] for key in ('e1', 'u')}
        if all(same_bits(mine[key], result.trace[key]) for key in ('e1', 'u')):
            equal += 1
            continue
        steps = min(m, len(result.trace['e1']))
        diff = np.nonzero((bits(mine['e1'][:steps]) != bits(result.trace['e1'][:steps]))
                          | (bits(mine['u'][:steps]) != bits(result.trace['u'][:steps])))[0]
        first.append((int(diff[0]) if len(diff) else steps, i))
    first.sort()
    return {'runs': len(results), 'bit_identical': equal,
            'first_differing_steps': [k for k, _ in first[:10]],
            'differing_runs': sorted(i for _, i in first)}


def rows_equal(a: Sequence[Dict], b: Sequence[Dict]) -> int:
    """How many rows are equal key for key (NaN equal to NaN)."""
    def same(x, y):
        return x == y or (isinstance(x, float) and isinstance(y, float) and x != x and y != y)
    return sum(all(same(ra[k], rb[k]) for k in ra) and ra.keys() == rb.keys()
               for ra, rb in zip(a, b))


def identity_report(machine: Compiled, uset: UncertaintySet, runs: int) -> Dict[str, Any]:
    """Part 1: the compiled traces against the numpy core's, and the libm functions' bits."""
    ids = list(range(runs))
    drawn, setups, controllers, references = built(uset, ids)
    rate = drawn[0][0].control_rate
    inputs = loop_inputs(setups, controllers, references, rate, uset.duration)
    outs = {name: machine.run(inputs, numpy_tanh=(name == 'numpy_tanh'), record=True)
            for name in ('libm_tanh', 'numpy_tanh')}
    refs: Dict[str, List[SimulationResult]] = {}
    for tanh_name, function in (('np.tanh', None), ('math.tanh', _math_tanh_each)):
        with tanh_as(function):
            _, s, c, r = built(uset, ids)
            refs[f'simulate_batch, {tanh_name}'] = simulate_batch(s, c, r, rate, uset.duration)
            _, s, c, r = built(uset, ids)
            refs[f'simulate, {tanh_name}'] = [simulate(*x, rate, uset.duration)
                                              for x in zip(s, c, r)]
    report: Dict[str, Any] = {'runs': runs, 'seconds': uset.duration, 'comparisons': []}
    for tanh_name in ('np.tanh', 'math.tanh'):      # the numpy core's two paths, each other
        report[f'simulate_vs_simulate_batch, {tanh_name}'] = sum(
            all(same_bits(a.trace[key], b.trace[key]) for key in ('e1', 'u', 'v', 'u_dl'))
            for a, b in zip(refs[f'simulate, {tanh_name}'],
                            refs[f'simulate_batch, {tanh_name}']))
    for variant, out in outs.items():
        for ref_name, results in refs.items():
            entry = {'compiled': variant, 'reference': ref_name,
                     **trace_identity(out, results)}
            report['comparisons'].append(entry)
    # the first cause, per differing run, against simulate() with its tanh as shipped and patched
    for variant, tanh_name, function in (('libm_tanh', 'np.tanh', None),
                                         ('numpy_tanh', 'np.tanh', None),
                                         ('libm_tanh', 'math.tanh', _math_tanh_each),
                                         ('numpy_tanh', 'math.tanh', _math_tanh_each)):
        entry = next(e for e in report['comparisons'] if e['compiled'] == variant
                     and e['reference'] == f'simulate, {tanh_name}')
        causes = []
        with tanh_as(function):     # every quantity of DETAIL, every run (not e1, u alone)
            for i in range(runs):
                found = first_difference(outs[variant]['detail'][:, i],
                                         reference_detail(uset, ids[i]))
                if found is not None:
                    causes.append({'run': ids[i], **found})
        entry['detail_bit_identical'] = runs - len(causes)
        entry['first_cause'] = causes
        counts: Dict[str, int] = {}
        for cause in causes:
            counts[str(cause.get('quantity'))] = counts.get(str(cause.get('quantity')), 0) + 1
        entry['first_quantity_counts'] = counts
    # the sweep rows
    numpy_rows = run_chunk(uset, ids)
    report['rows_equal_run_chunk'] = {
        variant: rows_equal(compiled_rows(machine, uset, ids, variant == 'numpy_tanh'),
                            numpy_rows) for variant in ('libm_tanh', 'numpy_tanh')}
    report['libm_functions'] = libm_check(machine, outs['numpy_tanh'])
    report['scalar_pow'] = pow_check(refs['simulate, np.tanh'], controllers, inputs['dt'])
    return report


def libm_check(machine: Compiled, out: Dict[str, Any]) -> Dict[str, Any]:
    """numba's sin, cos, exp, tanh against numpy's and math's on the arguments that occurred."""
    args, detail = out['args'], out['detail']
    alive = np.arange(args.shape[0])[:, None] < out['done'][None, :]
    fixed = len(ARGS_FIXED)
    groups = {'sin': np.concatenate([args[..., 0][alive], args[..., 4][alive]]),
              'cos': np.concatenate([args[..., j][alive] for j in (1, 2, 3, 4)]),
              'exp': args[..., fixed:][alive].reshape(-1),
              'tanh': np.concatenate([detail[..., DETAIL.index('tanh_arg_robust')][alive],
                                      detail[..., DETAIL.index('tanh_arg_branch')][alive]])}
    kinds = {'sin': (0, np.sin, math.sin), 'cos': (1, np.cos, math.cos),
             'exp': (2, np.exp, math.exp), 'tanh': (3, np.tanh, math.tanh)}
    report = {}
    for name, x in groups.items():
        x = np.unique(x)
        kind, np_function, math_function = kinds[name]
        numba_values = np.empty_like(x)
        machine.functions['_libm'](kind, x, numba_values)
        math_values = np.array([math_function(v) for v in x.tolist()])
        report[name] = {'distinct_arguments': int(len(x)),
                        'numba_ne_numpy': int((bits(numba_values) != bits(np_function(x))).sum()),
                        'numba_ne_math': int((bits(numba_values) != bits(math_values)).sum()),
                        'numpy_ne_math': int((bits(np_function(x)) != bits(math_values)).sum())}
    loop_values = np.empty_like(groups['tanh'])
    meta = np.zeros(6, dtype=np.uintp)
    meta[5] = machine.loop_data
    machine.functions['_tanh_into'](groups['tanh'], loop_values, len(loop_values), True,
                                    machine.loop, meta)
    report['tanh']['numpy_loop_from_numba_ne_numpy'] = int(
        (bits(loop_values) != bits(np.tanh(groups['tanh']))).sum())
    return report


def pow_check(results: Sequence[SimulationResult], controllers: Sequence,
              dt: float) -> Dict[str, Any]:
    """The inverse update's (r / r_n)**2: Python's float pow (simulate) against x*x (batch)."""
    differs = scale_differs = total = 0
    for result, controller in zip(results, controllers):
        c = controller.law.coefficients(dt)
        steps_of = inverse_steps(c.inverse_gains, dt)
        for r in result.trace['r'].tolist():
            q = r / steps_of.normalization
            total += 1
            differs += q ** 2 != q * q
            scale_differs += (steps_of.dt * r / (1.0 + q ** 2)
                              != steps_of.dt * r / (1.0 + q * q))
    return {'updates': total, 'pow_ne_square': differs, 'scale_differs': scale_differs}


# ---------------------------------------------------------------------------------------------
# Part 2: run-steps per second, side by side

def timed(function: Callable[[], Any]) -> Tuple[float, float]:
    """(wall s, CPU s of this process) of one call."""
    wall, cpu = time.perf_counter(), time.process_time()
    function()
    return time.perf_counter() - wall, time.process_time() - cpu


def summary(values: Sequence[float]) -> Dict[str, float]:
    return {'median': float(np.median(values)), 'min': float(min(values)),
            'max': float(max(values)), 'n': len(values)}


def contenders_of(machine: Compiled, uset: UncertaintySet, size: int
                  ) -> Dict[str, Callable[[], Any]]:
    """What is timed for B = size: each makes the rows of runs 0 .. size - 1 (or the loop)."""
    ids = list(range(size))
    drawn, setups, controllers, references = built(uset, ids)
    inputs = loop_inputs(setups, controllers, references, drawn[0][0].control_rate,
                         uset.duration)
    contenders: Dict[str, Callable[[], Any]] = {
        'compiled_numpy_tanh_rows': lambda: compiled_rows(machine, uset, ids, True),
        'compiled_libm_tanh_rows': lambda: compiled_rows(machine, uset, ids, False),
        'compiled_numpy_tanh_kernel': lambda: machine.run(inputs, True),
        'compiled_libm_tanh_kernel': lambda: machine.run(inputs, False),
        # run_chunk runs one run alone (scalar): simulate_batch of that one run instead
        'numpy_batched': (lambda: run_chunk(uset, ids)) if size > 1
        else (lambda: numpy_batch_rows(uset, ids))}
    if size == 1:
        contenders['scalar_simulate'] = lambda: run_chunk(uset, ids)
    return contenders


def timing_report(machine: Compiled, uset: UncertaintySet, sizes: Sequence[int],
                  repeats: int) -> List[Dict[str, Any]]:
    """Run-steps per second (wall and CPU) per B, each contender once per repeat in turn."""
    steps = int(round(uset.duration * uset.scenario.control_rate))
    report = []
    for size in sizes:
        contenders = contenders_of(machine, uset, size)
        for name, function in contenders.items():      # warm: the compiled ones are cheap
            if name.startswith('compiled'):
                function()
        wall: Dict[str, List[float]] = {name: [] for name in contenders}
        cpu: Dict[str, List[float]] = {name: [] for name in contenders}
        for _ in range(repeats):
            for name, function in contenders.items():
                w, c = timed(function)
                wall[name].append(size * steps / w)
                cpu[name].append(size * steps / c if c > 0 else math.nan)
        report.append({'B': size, 'steps': steps,
                       'wall': {name: summary(v) for name, v in wall.items()},
                       'cpu': {name: summary(v) for name, v in cpu.items()},
                       'load_average': os.getloadavg()})
        print(f'  B = {size}: done', file=sys.stderr, flush=True)
    return report


# ---------------------------------------------------------------------------------------------
# Part 3: compile and import times, in fresh processes

def child_compile() -> Dict[str, Any]:
    """In a fresh process: numba's import, the first and the second call of a small loop."""
    started = time.perf_counter()
    import numba
    imported = time.perf_counter() - started
    machine = Compiled(cache=True)
    uset = random_deadzones(load_scenario(scenario_path(SCENARIO)), 2, 0.01, CONTROLLER)
    _, setups, controllers, references = built(uset, [0, 1])
    inputs = loop_inputs(setups, controllers, references, uset.scenario.control_rate, 0.01)
    first, _ = timed(lambda: machine.run(inputs, True))
    second, _ = timed(lambda: machine.run(inputs, True))
    stats = machine.functions['_closed_loop'].stats
    return {'numba_import_s': imported, 'first_call_s': first, 'second_call_s': second,
            'cache_hits': sum(stats.cache_hits.values()),
            'cache_misses': sum(stats.cache_misses.values()), 'numba': numba.__version__}


def compile_report() -> Dict[str, Any]:
    """Cold (empty cache) and warm (cache=True, from a second process) first calls; imports."""
    cache_dir = tempfile.mkdtemp(prefix='compiled_step_probe_cache_')
    env = {**os.environ, 'NUMBA_CACHE_DIR': cache_dir}
    runs = []
    for label in ('cold (empty cache, compiles and saves)', 'warm (cache=True, loads)',
                  'warm again'):
        done = subprocess.run([sys.executable, os.path.abspath(__file__), '--child-compile'],
                              capture_output=True, text=True, env=env, check=True)
        runs.append({'process': label, **json.loads(done.stdout.strip().splitlines()[-1])})
    imports = subprocess.run([sys.executable, '-X', 'importtime', '-c',
                              'import numpy; import numba'], capture_output=True, text=True,
                             env=env, check=True).stderr.splitlines()
    cumulative = {line.split('|')[2].strip(): int(line.split('|')[1])
                  for line in imports if line.startswith('import time:')
                  and line.split('|')[1].strip().isdigit()}
    return {'cache_dir': cache_dir, 'processes': runs,
            'importtime_cumulative_us': {name: cumulative.get(name)
                                         for name in ('numpy', 'numba')}}


# ---------------------------------------------------------------------------------------------
# Output

def rate(entry: Dict[str, float]) -> str:
    return f"{entry['median']:.3g} ({entry['min']:.3g}-{entry['max']:.3g})"


def tables(report: Dict[str, Any]) -> List[str]:
    """The report as Markdown."""
    lines = [f"# compiled step probe, {report['started']}", '',
             f"load average at start {report['load_average_start']}, at end "
             f"{report['load_average_end']}; {report['machine']}", '']
    ident = report.get('identity')
    if ident:
        lines += [f"## bit-identity: {ident['runs']} runs of {ident['seconds']:g} s, traces "
                  'e1 and u at every step', '',
                  '| compiled tanh | reference | runs bit-identical (e1, u) | first differing '
                  'steps | runs bit-identical (every DETAIL quantity) | first quantity to '
                  'differ (runs) |', '|---|---|---|---|---|---|']
        for e in ident['comparisons']:
            counts = e.get('first_quantity_counts')
            lines.append(f"| {e['compiled']} | {e['reference']} | {e['bit_identical']} of "
                         f"{e['runs']} | {e['first_differing_steps'][:5]} | "
                         f"{e.get('detail_bit_identical', '')} | "
                         f"{'' if counts is None else counts} |")
        lines += ['', 'simulate() and simulate_batch bit-identical (e1, u, v, u_dl), runs: '
                  f"{ident['simulate_vs_simulate_batch, np.tanh']} (np.tanh), "
                  f"{ident['simulate_vs_simulate_batch, math.tanh']} (math.tanh patched)", '',
                  f"rows equal to run_chunk's: {ident['rows_equal_run_chunk']}", '',
                  '| function | distinct arguments | numba != numpy | numba != math | '
                  'numpy != math |', '|---|---|---|---|---|']
        for name, e in ident['libm_functions'].items():
            lines.append(f"| {name} | {e['distinct_arguments']} | {e['numba_ne_numpy']} | "
                         f"{e['numba_ne_math']} | {e['numpy_ne_math']} |")
        lines += ['', f"numpy's tanh loop called from numba != np.tanh: "
                  f"{ident['libm_functions']['tanh']['numpy_loop_from_numba_ne_numpy']}",
                  f"scalar (r/r_n)**2 (libm pow) vs x*x: {ident['scalar_pow']}", '']
    timing = report.get('timing')
    if timing:
        names = list(timing[-1]['wall'])
        for clock in ('wall', 'cpu'):
            lines += [f'## run-steps per second, one thread ({clock} time; median (min-max) '
                      f"of {timing[0]['wall'][names[0]]['n']})", '',
                      '| B | ' + ' | '.join(names + ['scalar simulate']) +
                      ' | compiled rows / numpy batched |',
                      '|---' * (len(names) + 3) + '|']
            for e in timing:
                values = e[clock]
                cells = [rate(values[n]) if n in values else '' for n in names]
                scalar = rate(values['scalar_simulate']) if 'scalar_simulate' in values else ''
                ratio = values['compiled_numpy_tanh_rows']['median'] \
                    / values['numpy_batched']['median']
                lines.append(f"| {e['B']} | " + ' | '.join(cells) + f' | {scalar} | '
                             f'{ratio:.1f} |')
            lines.append('')
    compile_times = report.get('compile')
    if compile_times:
        lines += ['## compile and import (fresh processes)', '',
                  '| process | numba import s | first call s | second call s | cache hits |',
                  '|---|---|---|---|---|']
        for p in compile_times['processes']:
            lines.append(f"| {p['process']} | {p['numba_import_s']:.3f} | "
                         f"{p['first_call_s']:.3f} | {p['second_call_s']:.4f} | "
                         f"{p['cache_hits']} |")
        lines += ['', f"this process's first call (empty cache): "
                  f"{report['in_process_first_call_s']:.3f} s",
                  f"python -X importtime, cumulative us: "
                  f"{compile_times['importtime_cumulative_us']}", '']
    return lines


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=50, help='runs of the bit-identity check')
    parser.add_argument('--seconds', type=float, default=2.0, help='seconds per run')
    parser.add_argument('--sizes', default='1,50,200,400,1000', help='B of the timings')
    parser.add_argument('--repeats', type=int, default=5, help='timings per contender and B')
    parser.add_argument('--out', default=DEFAULT_OUT, help='the JSON report')
    parser.add_argument('--skip-identity', action='store_true')
    parser.add_argument('--skip-timing', action='store_true')
    parser.add_argument('--skip-compile', action='store_true')
    parser.add_argument('--child-compile', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child_compile:
        print(json.dumps(child_compile()))
        return 0
    # this process compiles into a fresh cache, never beside the source (tools/__pycache__)
    os.environ['NUMBA_CACHE_DIR'] = tempfile.mkdtemp(prefix='compiled_step_probe_main_')
    sizes = [int(s) for s in args.sizes.split(',')]
    import numba
    report: Dict[str, Any] = {
        'started': datetime.datetime.now().astimezone().isoformat(timespec='seconds'),
        'load_average_start': os.getloadavg(), 'nice': os.nice(0),
        'machine': f'{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, '
                   f'python {platform.python_version()}, numpy {np.__version__}, '
                   f'numba {numba.__version__}',
        'scenario': SCENARIO, 'controller': CONTROLLER}
    scenario = load_scenario(scenario_path(SCENARIO))
    uset = random_deadzones(scenario, max(sizes + [args.runs]), args.seconds, CONTROLLER)
    machine = Compiled(cache=True)
    probe = random_deadzones(scenario, 2, 0.01, CONTROLLER)
    _, s, c, r = built(probe, [0, 1])
    first, _ = timed(lambda: machine.run(loop_inputs(s, c, r, scenario.control_rate, 0.01),
                                         True))
    report['in_process_first_call_s'] = first
    if not args.skip_identity:
        print('bit-identity ...', file=sys.stderr, flush=True)
        report['identity'] = identity_report(machine, uset, args.runs)
    if not args.skip_timing:
        print('timing ...', file=sys.stderr, flush=True)
        report['timing'] = timing_report(machine, uset, sizes, args.repeats)
    if not args.skip_compile:
        print('compile times ...', file=sys.stderr, flush=True)
        report['compile'] = compile_report()
    report['load_average_end'] = os.getloadavg()
    report['finished'] = datetime.datetime.now().astimezone().isoformat(timespec='seconds')
    print('\n'.join(tables(report)))
    with open(args.out, 'w') as f:
        json.dump(report, f, indent=1, default=str)
    print(f'wrote {args.out}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
