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

"""Closed-loop simulation: controller sampled at a fixed rate, actuator output held (ZOH).

The ROS nodes call the very same step functions (``ControlLaw.step``,
``Actuator.output``, ``model.advance``) at the same instants, so a lockstep SIL run
reproduces this simulation.

The controller sees the sensor's measurement (``Sensor.measure``, plant side; the exact sensor
passes the true state); the trace and every metric use the true state.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional, Union

import numpy as np

from .control_law import ControlLaw, OracleInverse
from .deadzone import Actuator
from .metrics import compute_metrics
from .model import PhysicalPlant, Plant, State, advance
from .observer import StateEstimatingController
from .reference import Reference
from .sensor import Sensor, SensorModel

Controller = Union[ControlLaw, OracleInverse, StateEstimatingController]

DIVERGENCE_LIMIT = 1e6   # |state|, |u| or a weight norm beyond this counts as diverged

# y1, y2, e1: the true state and error; y1_measured: the angle the controller was given
TRACE_KEYS = ('t', 'y1', 'y2', 'theta_d', 'dtheta_d', 'e1', 'u', 'v', 'r',
              'u_dc', 'u_dl', 'u_dr', 'g_hat', 'y1_measured', 'sigma')
NORM_KEYS = ('norm_Va', 'norm_Vb', 'norm_Wb', 'zeta')
ADAPTIVE_STATE_EVERY = 100   # control steps between samples of the adaptive state


def period_ns(control_rate: float) -> int:
    """The control period in integer nanoseconds, as the ROS clock counts it."""
    if not (math.isfinite(control_rate) and control_rate > 0.0):
        raise ValueError(f'control_rate = {control_rate} must be a finite rate > 0 Hz')
    return int(round(1e9 / control_rate))


def control_instant(k: int, period: int) -> float:
    """t_k in seconds, computed from integer nanoseconds exactly as the nodes do."""
    return (k * period) / 1e9


@dataclass
class PlantSetup:
    """Everything the plant node owns: dynamics, actuator, initial state, step size."""

    plant: Plant
    actuator: Actuator
    initial_state: State
    integration_step: float      # s, the largest RK4 step
    sensor: SensorModel = SensorModel()     # exact: joint_states carries the true state


@dataclass
class SimulationResult:
    """The samples at every control instant up to the end (or divergence) and the metrics.

    ``adaptive_state`` samples the weight norms and zeta every ADAPTIVE_STATE_EVERY steps
    (key ``t`` for the instants), empty for a law without adaptive state.
    """

    trace: Dict[str, np.ndarray]
    metrics: Dict[str, object]
    adaptive_state: Dict[str, np.ndarray] = field(default_factory=dict)
    pressure_clamped_steps: int = 0


def simulate(setup: PlantSetup, controller: Controller, reference: Reference,
             control_rate: float, duration: float,
             divergence_limit: float = DIVERGENCE_LIMIT) -> SimulationResult:
    """Run the closed loop for ``duration`` seconds; divergence is reported, never raised."""
    period = period_ns(control_rate)
    dt = period / 1e9
    steps = int(round(duration * 1e9 / period))
    trace = {key: np.zeros(steps) for key in TRACE_KEYS}
    state = setup.initial_state
    clamp_check = setup.plant.pressure_clamped if isinstance(setup.plant, PhysicalPlant) else None
    clamped = 0
    diverged_at: Optional[float] = None
    adaptive: Dict[str, list] = {key: [] for key in ('t',) + NORM_KEYS}
    sensor = Sensor(setup.sensor)
    done = 0
    with np.errstate(over='ignore', invalid='ignore'):
        for k in range(steps):
            t = control_instant(k, period)
            ref = reference.sample(t)
            measured = sensor.measure(state[0], state[1])
            out = controller.step(measured.position, measured.velocity, ref, dt)
            v = setup.actuator.output(out.u)
            row = (t, state[0], state[1], ref.position, ref.velocity, state[0] - ref.position,
                   out.u, v, out.r, out.u_dc, out.u_dl, out.u_dr, out.g_hat, measured.position,
                   out.sigma)
            if not all(math.isfinite(x) and abs(x) < divergence_limit for x in row):
                diverged_at = t
                break
            for key, value in zip(TRACE_KEYS, row):
                trace[key][k] = value
            done = k + 1
            if k % ADAPTIVE_STATE_EVERY == 0:
                _sample_norms(adaptive, t, controller.norms())
            if clamp_check is not None and clamp_check(v):
                clamped += 1
            state = advance(setup.plant, state, v, t, dt, setup.integration_step)
    trace = {key: values[:done] for key, values in trace.items()}
    metrics = run_metrics(trace, controller.norms(), diverged_at, done, period, divergence_limit)
    adaptive_state = {key: np.asarray(values, dtype=float) for key, values in adaptive.items()} \
        if adaptive['norm_Va'] else {}
    return SimulationResult(trace, metrics, adaptive_state, clamped)


def run_metrics(trace: Dict[str, np.ndarray], norms: Dict[str, Optional[float]],
                diverged_at: Optional[float], done: int, period: int,
                divergence_limit: float) -> Dict[str, object]:
    """The metrics of a run of ``done`` steps; a weight norm beyond the limit at its end diverged.

    ``diverged_at``: the instant a sample left the limit, None if none did.
    """
    if diverged_at is None and any(
            n is not None and not (math.isfinite(n) and n < divergence_limit)
            for n in norms.values()):
        diverged_at = control_instant(done, period)
    return compute_metrics(trace['t'], trace['e1'], trace['u'], trace['v'],
                           norms if diverged_at is None else None, diverged_at)


def _sample_norms(samples: Dict[str, list], t: float, norms: Dict[str, Optional[float]]) -> None:
    if norms['norm_Va'] is None:
        return
    samples['t'].append(t)
    for key in NORM_KEYS:
        samples[key].append(norms[key])
