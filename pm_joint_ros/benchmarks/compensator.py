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


"""The compensator section: the paper's static NN2 against the same network as a fixed point.

A recurrent compensator must solve ``u_dl = NN(u_dc - u_dl + u_dr, ...)`` at every step. Research
code: no controller solves the fixed point; this measures what it would cost per step,
on NN2's weights after a run of the bench's scenario and the inputs of that run.
"""
from __future__ import annotations

import time
from typing import Dict, List, Tuple

import numpy as np

from ..core.network import sigmoid
from ..core.scenarios import Scenario
from ..output.tables import spread_text
from .controller import closed_loop_inputs
from .harness import BenchRun, spread

TOLERANCE = 1e-9    # V, |u_dl(i+1) - u_dl(i)| that ends the fixed-point iteration
MAX_ITERATIONS = 1000


def nn2_output(w_b: np.ndarray, v_b: np.ndarray, y_in: np.ndarray) -> float:
    """u_dl = V_b^T Psi(W_b^T Y2), with the bias unit of Psi (16)."""
    return float(np.dot(v_b[:-1], sigmoid(np.dot(y_in, w_b)))) + float(v_b[-1])


def fixed_point_output(w_b: np.ndarray, v_b: np.ndarray, y_in: np.ndarray, u_dc: float,
                       u_dr: float, start: float) -> Tuple[float, int, bool]:
    """The recurrent compensator: solve u_dl = NN(u_dc - u_dl + u_dr, ...) by iteration.

    ``y_in`` is Y2 with its first entry to be replaced by the applied command; iteration starts
    from ``start`` (the previous step's solution). Returns (u_dl, iterations, converged).
    """
    y_rec = y_in.copy()
    u_dl = start
    for iteration in range(1, MAX_ITERATIONS + 1):
        y_rec[0] = u_dc - u_dl + u_dr
        new = nn2_output(w_b, v_b, y_rec)
        if abs(new - u_dl) < TOLERANCE:
            return new, iteration, True
        u_dl = new
    return u_dl, MAX_ITERATIONS, False


def compensator_inputs(scenario: Scenario, seconds: float):
    """NN2's weights after ``seconds`` of the paper's scenario and its inputs at every step."""
    controller, result, _ = closed_loop_inputs(scenario, seconds)
    gains, trace = controller.gains, result.trace
    norms = float(np.linalg.norm(controller.w_b) + np.linalg.norm(controller.v_b))
    inputs = np.column_stack([trace['u_dc'], trace['r'] / gains.alpha,
                              np.full(trace['r'].size, gains.xi), np.full(trace['r'].size, norms),
                              np.ones(trace['r'].size)])
    return controller.w_b, controller.v_b, inputs, trace['u_dc'], trace['u_dr']


def compare(scenario: Scenario, repeats: int, seconds: float) -> Dict[str, object]:
    """µs per step of the static NN2 and of the fixed point, interleaved, and the iterations."""
    w_b, v_b, inputs, u_dc, u_dr = compensator_inputs(scenario, seconds)
    rows = [inputs[k] for k in range(inputs.shape[0])]
    iterations: List[int] = []
    failures = [0]

    def static() -> float:
        start = time.perf_counter()
        for y_in in rows:
            nn2_output(w_b, v_b, y_in)
        return (time.perf_counter() - start) / len(rows) * 1e6

    def recurrent() -> float:
        iterations.clear()
        failures[0] = 0
        u_dl = 0.0
        start = time.perf_counter()
        for k, y_in in enumerate(rows):
            u_dl, count, converged = fixed_point_output(w_b, v_b, y_in, u_dc[k], u_dr[k], u_dl)
            iterations.append(count)
            failures[0] += not converged
        return (time.perf_counter() - start) / len(rows) * 1e6
    static_us, recurrent_us = [], []
    for _ in range(repeats):          # interleaved: both sides see the same machine state
        static_us.append(static())
        recurrent_us.append(recurrent())
    return {'static_us': spread(static_us), 'fixed_point_us': spread(recurrent_us),
            'iterations_median': float(np.median(iterations)),
            'iterations_max': int(np.max(iterations)), 'not_converged': failures[0],
            'steps': len(rows), 'weights_after_s': seconds}


def measure(run: BenchRun) -> Dict[str, object]:
    return compare(run.scenario, run.repeats, run.seconds)


def table(c: Dict[str, object]) -> List[str]:
    return ['| NN2 compensator, per step | µs, median (min-max) | iterations |',
            '|---|---|---|',
            f"| static (the paper) | {spread_text(c['static_us'])} | 1 |",
            f"| fixed point to {TOLERANCE:g} V | {spread_text(c['fixed_point_us'])}"
            f" | median {c['iterations_median']:g}, max {c['iterations_max']}, "
            f"{c['not_converged']} of {c['steps']} not converged |", '']
