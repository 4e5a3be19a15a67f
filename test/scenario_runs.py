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

"""Helpers every part of the suite shares, without ROS: the scenario files and offline runs."""
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from pm_joint_ros.core.scenarios import Scenario, load_scenario
from pm_joint_ros.study import run

CONFIG = Path(__file__).resolve().parent.parent / 'config'


def load_every_scenario() -> dict:
    """Every scenario file of config/, by stem."""
    return {path.stem: load_scenario(path) for path in sorted(CONFIG.glob('*.yaml'))}


def scenario(name: str) -> Scenario:
    return load_scenario(CONFIG / f'{name}.yaml')


def run_cache(scenarios: dict, duration: float,
              side_by_side: Sequence[Tuple[str, str]] = ()) -> Callable:
    """``get(name, controller='adaptive_nn:default', rate=None)``: an offline run, cached.

    Each run of ``duration`` s is computed once. The runs ``side_by_side`` ((name, controller)
    pairs) are computed at once, each in a process of its own, so that long runs use every core
    (spawned, not forked: a pytest-xdist worker has threads of its own).
    """
    cache = {}
    if side_by_side:
        with ProcessPoolExecutor(max_workers=len(side_by_side),
                                 mp_context=multiprocessing.get_context('spawn')) as pool:
            results = pool.map(run, [scenarios[name] for name, _ in side_by_side],
                               [controller for _, controller in side_by_side],
                               [duration] * len(side_by_side))
            cache.update({(name, controller, None): result
                          for (name, controller), result in zip(side_by_side, results)})

    def get(name: str, controller: str = 'adaptive_nn:default', rate: Optional[float] = None):
        key = (name, controller, rate)
        if key not in cache:
            cache[key] = run(scenarios[name], controller, duration, rate)
        return cache[key]
    return get


def rms_between(trace: dict, start: float, end: float) -> float:
    """RMS of e1 over start <= t < end of a run's trace."""
    t, e1 = trace['t'], trace['e1']
    window = (t >= start) & (t < end)
    return float(np.sqrt(np.mean(e1[window] ** 2)))
