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

"""A tune's figure: each trial's objective and pass rate, and the best so far."""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import _save  # noqa: E402


def objective_figure(numbers: Sequence[int], losses: Sequence[float],
                     pass_rates: Sequence[float], objective: str, title: str,
                     path: Path) -> Path:
    """The objective of every trial (log scale) with its running minimum; the pass rates below."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True,
                                      constrained_layout=True)
    losses = np.asarray(losses, dtype=float)
    top.semilogy(numbers, losses, '.', color='tab:blue', label='trial')
    top.semilogy(numbers, np.minimum.accumulate(losses), color='tab:red', label='best so far')
    if objective.startswith('cvar_'):
        top.axhline(1.0, color='gray', linewidth=1, linestyle='--', label='at the bars')
    top.set_ylabel(objective)
    top.legend(fontsize=8)
    bottom.plot(numbers, 100 * np.asarray(pass_rates, dtype=float), '.', color='tab:green')
    bottom.set_ylabel('pass rate on the draws (%)')
    bottom.set_xlabel('trial')
    fig.suptitle(title)
    return _save(fig, path)
