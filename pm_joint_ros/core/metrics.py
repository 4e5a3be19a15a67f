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

"""Run metrics of docs/design.md §5, with the same keys wherever metrics are written."""
from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

STEADY_STATE_START = 5.0   # s: the steady-state window is t >= 5 s
# the windows a long run is judged over for drift: [20, 40), [40, 60), ... s, each whole
WINDOW_START = 20.0        # s: after the transient
WINDOW_LENGTH = 20.0       # s: as long as the 20 s runs the bars were set on

METRIC_KEYS = ('rms_e1', 'rms_e1_ss', 'max_e1_ss', 't_settle_005', 't_settle_001',
               'rms_u', 'max_u', 'rms_v', 'max_v', 'tv_u_ss',
               'rms_e1_worst_window', 'tv_u_worst_window',
               'norm_Va', 'norm_Vb', 'norm_Wb', 'zeta', 'diverged', 'diverged_at')


def _rms(x: np.ndarray) -> Optional[float]:
    return float(np.sqrt(np.mean(x * x))) if x.size else None


def _max_abs(x: np.ndarray) -> Optional[float]:
    return float(np.max(np.abs(x))) if x.size else None


def settling_time(t: np.ndarray, e1: np.ndarray, band: float) -> Optional[float]:
    """The time after which |e1| stays below ``band`` to the end; None if it never does."""
    outside = np.nonzero(np.abs(e1) >= band)[0]
    if outside.size == 0:
        return float(t[0]) if t.size else None
    last = outside[-1]
    return float(t[last + 1]) if last + 1 < t.size else None


def total_variation_rate(t: np.ndarray, u: np.ndarray) -> Optional[float]:
    """sum |u_{k+1} - u_k| per second: how much the command chatters."""
    if t.size < 2 or t[-1] <= t[0]:
        return None
    return float(np.sum(np.abs(np.diff(u))) / (t[-1] - t[0]))


def windows(t: np.ndarray, start: float = WINDOW_START,
            length: float = WINDOW_LENGTH) -> List[np.ndarray]:
    """Masks of the whole windows [start + i length, start + (i + 1) length) the samples cover.

    The run covers its last sample's period too (a 600 s run at 1 kHz ends at t = 599.999 s and
    holds [580, 600)); a tail shorter than a window is left out. A run too short for one whole
    window has the steady-state window (t >= STEADY_STATE_START) as its only one.
    """
    end = t[-1] + (t[-1] - t[0]) / (t.size - 1) if t.size > 1 else -math.inf
    count = int(math.floor((end - start) / length + 1e-9)) if end > start else 0
    if count < 1:
        return [t >= STEADY_STATE_START]
    return [(t >= start + i * length) & (t < start + (i + 1) * length) for i in range(count)]


def worst_window(t: np.ndarray, e1: np.ndarray, u: np.ndarray
                 ) -> Tuple[Optional[float], Optional[float]]:
    """The largest RMS of e1 and the largest total variation rate of u over ``windows(t)``.

    Each is its own window's worst (they may be different windows); None without samples.
    """
    masks = windows(t)
    rms = [x for x in (_rms(e1[w]) for w in masks) if x is not None]
    tv = [x for x in (total_variation_rate(t[w], u[w]) for w in masks) if x is not None]
    return max(rms, default=None), max(tv, default=None)


def compute_metrics(t: Sequence[float], e1: Sequence[float], u: Sequence[float],
                    v: Sequence[float], norms: Optional[Dict[str, Optional[float]]] = None,
                    diverged_at: Optional[float] = None) -> Dict[str, object]:
    """Metrics of one run from its samples at the control instants.

    ``v`` may hold fewer samples than ``t`` (its metrics are over the whole run). For a diverged
    run the samples are those before divergence, all finite.
    """
    t, e1, u, v = (np.asarray(a, dtype=float) for a in (t, e1, u, v))
    ss = t >= STEADY_STATE_START
    metrics: Dict[str, object] = {
        'rms_e1': _rms(e1), 'rms_e1_ss': _rms(e1[ss]), 'max_e1_ss': _max_abs(e1[ss]),
        't_settle_005': settling_time(t, e1, 0.05), 't_settle_001': settling_time(t, e1, 0.01),
        'rms_u': _rms(u), 'max_u': _max_abs(u), 'rms_v': _rms(v), 'max_v': _max_abs(v),
        'tv_u_ss': total_variation_rate(t[ss], u[ss]),
    }
    metrics['rms_e1_worst_window'], metrics['tv_u_worst_window'] = worst_window(t, e1, u)
    norms = norms or {}
    for key in ('norm_Va', 'norm_Vb', 'norm_Wb', 'zeta'):
        value = norms.get(key)
        metrics[key] = value if value is not None and math.isfinite(value) else None
    metrics['diverged'] = diverged_at is not None
    metrics['diverged_at'] = diverged_at
    return metrics


COMPENSATION_KEYS = ('corr_udl_eta', 'max_u_after_1s')
START_UP = 1.0   # s: |u| is checked against the input limit after the start-up transient


def compensation_metrics(t: Sequence[float], u: Sequence[float], v: Sequence[float],
                         u_dl: Sequence[float]) -> Dict[str, Optional[float]]:
    """Whether the compensator does the work.

    ``corr_udl_eta``: correlation over t >= 5 s of the compensation term ``u_dl`` of (10) with
    the actuator's effect ``eta = v - u`` (``D(u) - u`` of (9) when there is no input limit);
    None when either is constant (no compensator, or no dead-zone). ``max_u_after_1s``: the
    largest ``|u|`` after the start-up transient.
    """
    t, u, v, u_dl = (np.asarray(a, dtype=float) for a in (t, u, v, u_dl))
    ss = t >= STEADY_STATE_START
    eta, comp = v[ss] - u[ss], u_dl[ss]
    corr = float(np.corrcoef(comp, eta)[0, 1]) \
        if comp.size > 1 and np.ptp(comp) > 0.0 and np.ptp(eta) > 0.0 else None
    return {'corr_udl_eta': corr, 'max_u_after_1s': _max_abs(u[t >= START_UP])}
