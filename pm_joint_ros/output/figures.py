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

"""Figures in the manner of the paper's Figs. 2-9, from traces of one or more runs."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..core.metrics import STEADY_STATE_START  # noqa: E402

Trace = Mapping[str, np.ndarray]


def run_figure(trace: Trace, title: str, path: Path) -> Path:
    """Tracking, tracking error with a zoomed inset, y2, and actuator input and output."""
    t = trace['t']
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
    ax = axes[0, 0]
    ax.plot(t, trace['theta_d'], 'k--', label=r'$\theta_d$')
    ax.plot(t, trace['y1'], label=r'$y_1 = \theta$')
    ax.set(xlabel='t (s)', ylabel='angle (rad)', title='tracking')
    ax.legend(loc='upper right')
    ax = axes[0, 1]
    ax.plot(t, trace['e1'])
    ax.set(xlabel='t (s)', ylabel=r'$e_1$ (rad)', title='tracking error')
    _zoom_inset(ax)
    ax = axes[1, 0]
    ax.plot(t, trace['dtheta_d'], 'k--', label=r"$\theta_d'$")
    ax.plot(t, trace['y2'], label=r'$y_2$')
    ax.set(xlabel='t (s)', ylabel='rad/s', title=r'state $y_2$')
    ax.legend(loc='upper right')
    ax = axes[1, 1]
    ax.plot(t, trace['u'], label='input u')
    ax.plot(t, trace['v'], label='output V = D(u)')
    ax.set(xlabel='t (s)', ylabel='V', title='actuator')
    _limit_to_steady_state(ax)
    ax.legend(loc='upper right')
    fig.suptitle(title)
    return _save(fig, path)


def overlay_figure(traces: Mapping[str, Trace], key: str, label: str, title: str,
                   path: Path) -> Path:
    """One quantity of several runs (one per controller) over time."""
    fig, ax = plt.subplots(figsize=(10, 4.5), constrained_layout=True)
    for name, trace in traces.items():
        ax.plot(trace['t'], trace[key], label=name, linewidth=1)
    ax.set(xlabel='t (s)', ylabel=label, title=title)
    _zoom_inset(ax)
    ax.legend(loc='upper right')
    return _save(fig, path)


def _steady_start(ax: plt.Axes) -> float:
    """Where the steady state begins for the lines of ``ax`` (half the run if it is shorter)."""
    end = max((float(np.max(line.get_xdata())) for line in ax.get_lines()
               if len(line.get_xdata())), default=0.0)
    return min(STEADY_STATE_START, 0.5 * end)


def _steady_span(ax: plt.Axes, start: float) -> float:
    """The largest |value| drawn in ``ax`` after ``start``; 0 if none is finite."""
    spans = [0.0]
    for line in ax.get_lines():
        x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        window = y[(x >= start) & np.isfinite(y)]
        if window.size:
            spans.append(float(np.max(np.abs(window))))
    return max(spans)


def _zoom_inset(ax: plt.Axes) -> None:
    """An inset that zooms on the steady state, where the error is too small to see."""
    start = _steady_start(ax)
    span = _steady_span(ax, start)
    if span == 0.0:
        return
    inset = ax.inset_axes([0.45, 0.45, 0.5, 0.45])
    for line in ax.get_lines():
        x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        keep = x >= start
        inset.plot(x[keep], y[keep], color=line.get_color(), linewidth=0.8)
    inset.set_ylim(-1.2 * span, 1.2 * span)
    inset.tick_params(labelsize=7)
    inset.set_title(f't >= {start:g} s', fontsize=8)


def _limit_to_steady_state(ax: plt.Axes) -> None:
    """Keep the start-up spike (hundreds of volts) from flattening the rest of the plot."""
    span = _steady_span(ax, _steady_start(ax))
    if span > 0.0:
        ax.set_ylim(-1.5 * span, 1.5 * span)


def _save(fig: plt.Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def file_stem(text: str) -> str:
    """``text`` as a file name: each run of characters but letters, digits, ``-._`` one ``_``."""
    return re.sub(r'[^A-Za-z0-9._-]+', '_', text).strip('_') or 'run'
