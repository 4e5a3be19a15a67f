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


"""The controller section: one control step, paper sizes and larger, and pd.

The controller steps on the states and references of a real closed-loop run of the bench's
scenario, so that it adapts as it does in a run.
"""
from __future__ import annotations

import time
from typing import Callable, Dict, List, Mapping, Sequence

from ..core.parameters import build_controller, build_plant, build_reference
from ..core.scenarios import Scenario
from ..core.simulation import simulate, SimulationResult
from ..output.tables import spread_text
from .harness import BenchRun, repeat

CASES = (('adaptive_nn, n = 11, m = 21 (paper)', 'adaptive_nn', 11, 21),
         ('adaptive_nn, n = 50, m = 100', 'adaptive_nn', 50, 100),
         ('pd', 'pd', 11, 21))


def closed_loop_inputs(scenario: Scenario, seconds: float):
    """A real closed-loop run, as inputs for step timings.

    The controller as it ended, the result (trace) and the reference at every control instant.
    """
    controller = build_controller(scenario.controller)
    reference = build_reference(scenario.controller)
    result = simulate(build_plant(scenario.plant), controller, reference, scenario.control_rate,
                      seconds)
    refs = [reference.sample(t) for t in result.trace['t']]
    return controller, result, refs


def step_measure(values: Mapping[str, object], result: SimulationResult, refs: Sequence,
                 dt: float) -> Callable[[], float]:
    """µs per step of a controller built from ``values``, reset and stepped through the run."""
    controller = build_controller(values)
    y1, y2 = result.trace['y1'], result.trace['y2']

    def measure() -> float:
        controller.reset()
        start = time.perf_counter()
        for k in range(y1.size):
            controller.step(y1[k], y2[k], refs[k], dt)
        return (time.perf_counter() - start) / y1.size * 1e6
    return measure


def step_rows(scenario: Scenario, repeats: int, steps: int) -> List[Dict[str, object]]:
    """The step time of every case, over ``steps`` control steps of the closed-loop run."""
    _, result, refs = closed_loop_inputs(scenario, steps / scenario.control_rate)
    dt = 1.0 / scenario.control_rate
    return [{'case': label,
             'step_us': repeat(step_measure({**scenario.controller, 'law': law,
                                             'hidden_dynamics': n, 'hidden_compensator': m},
                                            result, refs, dt), repeats)}
            for label, law, n, m in CASES]


def measure(run: BenchRun) -> List[Dict[str, object]]:
    return step_rows(run.scenario, run.repeats, int(run.seconds * 1000))


def table(rows: List[Dict[str, object]]) -> List[str]:
    return ['| controller step | µs, median (min-max) |', '|---|---|',
            *(f"| {r['case']} | {spread_text(r['step_us'])} |" for r in rows), '']
