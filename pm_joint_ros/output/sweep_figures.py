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

"""A sweep's figures: a histogram per metric, and a metric over two swept parameters.

Failures (diverged, or outside a bar) are marked, so the failure region of the uncertainty set
is visible at a glance.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Mapping, Optional, Sequence

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import _save  # noqa: E402

Row = Mapping[str, object]


def histograms(rows: Sequence[Row], metrics: Sequence[str], bars: Mapping[str, float],
               title: str, path: Path) -> Path:
    """One panel per metric: the histogram of its values over the runs, its bar as a red line.

    A metric spanning more than two decades is drawn over log10 of its positive values.
    """
    cols = 4
    rows_n = math.ceil(len(metrics) / cols)
    fig, axes = plt.subplots(rows_n, cols, figsize=(14, 2.6 * rows_n), constrained_layout=True,
                             squeeze=False)
    for ax, key in zip(axes.flat, metrics):
        values = np.array([r[key] for r in rows if r[key] is not None], dtype=float)
        missing = len(rows) - values.size
        label = key
        bound = bars.get(key)
        positive = values[values > 0]
        if positive.size == values.size and values.size and \
                np.max(positive) > 100 * np.min(positive):
            values, label = np.log10(positive), f'log10 {key}'
            bound = math.log10(bound) if bound is not None and bound > 0 else None
        if values.size:
            ax.hist(values, bins=min(40, max(5, values.size // 5)), color='tab:blue')
        if bound is not None:
            ax.axvline(bound, color='red', linewidth=1.5, label='bar')
        ax.set_title(label + (f' ({missing} missing)' if missing else ''), fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(metrics):]:
        ax.set_visible(False)
    fig.suptitle(title)
    return _save(fig, path)


def _axis_values(rows: Sequence[Row], name: str) -> tuple:
    """Numbers to plot a parameter at, and tick labels for one that is not a number."""
    raw = [r[name] for r in rows]
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in raw):
        return np.array(raw, dtype=float), None
    labels = sorted({str(v) for v in raw})
    return np.array([labels.index(str(v)) for v in raw], dtype=float), labels


def metric_scatter(rows: Sequence[Row], metric: str, x_name: str, y_name: Optional[str],
                   failed: Sequence[bool], title: str, path: Path) -> Path:
    """``metric`` (colour, log10) over two swept parameters; failures as red crosses.

    With one parameter (``y_name`` None) the metric itself is the vertical axis.
    """
    fig, ax = plt.subplots(figsize=(8, 6), constrained_layout=True)
    x, x_labels = _axis_values(rows, x_name)
    value = np.array([np.nan if r[metric] is None else float(r[metric]) for r in rows])
    fails = np.asarray(failed, dtype=bool)
    shown = np.log10(np.where(value > 0, value, np.nan))
    if y_name is None:
        y, y_labels = shown, None
        ax.scatter(x[~fails], y[~fails], s=12, color='tab:blue', label='passed')
        ax.set_ylabel(f'log10 {metric}')
    else:
        y, y_labels = _axis_values(rows, y_name)
        points = ax.scatter(x[~fails], y[~fails], c=shown[~fails], s=14, cmap='viridis',
                            label='passed')
        if (~fails).any():
            fig.colorbar(points, ax=ax, label=f'log10 {metric}')
        ax.set_ylabel(y_name)
    y_fail = np.where(np.isfinite(y[fails]), y[fails], np.nanmax(y) if np.isfinite(y).any()
                      else 0.0) if y_name is None else y[fails]
    ax.scatter(x[fails], y_fail, marker='x', s=30, color='red',
               label=f'failed ({int(fails.sum())})')
    for labels, axis in ((x_labels, ax.xaxis), (y_labels, ax.yaxis)):
        if labels:
            axis.set_ticks(range(len(labels)), labels)
    ax.set_xlabel(x_name)
    ax.set_title(title)
    ax.legend(loc='best', fontsize=8)
    return _save(fig, path)


def sweep_figures(rows: Sequence[Row], metrics: Sequence[str], bars: Mapping[str, float],
                  metric: str, swept: Sequence[str], failed: Sequence[bool], title: str,
                  out: Path) -> List[Path]:
    """histograms.png and, if a parameter is swept, scatter.png (metric over ``swept[:2]``)."""
    paths = [histograms(rows, metrics, bars, title, out / 'histograms.png')]
    if swept:
        paths.append(metric_scatter(rows, metric, swept[0], swept[1] if len(swept) > 1 else None,
                                    failed, f'{title}: {metric}', out / 'scatter.png'))
    return paths
