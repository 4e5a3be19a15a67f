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


"""The offline section: simulated seconds per wall second of the offline simulation."""
from __future__ import annotations

import time
from typing import Callable, Dict, List

from ..core.parameters import build_controller, build_plant, build_reference
from ..core.scenarios import Scenario
from ..core.simulation import simulate
from ..output.tables import spread_text
from .harness import BenchRun, repeat

CONTROL_RATES = (1000.0, 10000.0)


def simulation_measure(scenario: Scenario, rate: float, seconds: float) -> Callable[[], float]:
    """Simulated seconds per wall second of one run of ``seconds`` at ``rate`` Hz."""
    def measure() -> float:
        controller = build_controller(scenario.controller)
        start = time.perf_counter()
        simulate(build_plant(scenario.plant), controller, build_reference(scenario.controller),
                 rate, seconds)
        return seconds / (time.perf_counter() - start)
    return measure


def measure(run: BenchRun) -> List[Dict[str, object]]:
    return [{'control_rate': rate, 'simulated_s_per_wall_s': repeat(
        simulation_measure(run.scenario, rate, run.seconds / 2), run.repeats)}
        for rate in CONTROL_RATES]


def table(rows: List[Dict[str, object]]) -> List[str]:
    return ['| offline simulation | simulated s per wall s |', '|---|---|',
            *(f"| {r['control_rate']:g} Hz | {spread_text(r['simulated_s_per_wall_s'])} |"
              for r in rows), '']
