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

"""Many closed loops at once over a leading batch axis, bit-identical to ``simulate``.

Every loop a study or a sweep builds: each law (``adaptive_nn``, ``pd``, ``nn_no_compensator``,
``adaptive_inverse``, the oracle) with any preset, a command limit, the observer; the normalized
and the physical plant, the valve limit, the dead-zone; the exact sensor or one with noise,
quantization and delay. ``simulate_batch`` is ``simulate``'s loop over B runs: the plant,
actuator and sensor of ``batch.plant``, the controller's own classes stacked over the runs
(``stacked_controller``: the law, inverse, observer and estimating wrapper are one code for one
run and for B, over ``operations.Runs``), the scalar RK4 integrator (``model.advance``) and the
scalar metrics. Each run's trace and metrics equal its scalar ``simulate`` bit for bit; a test
holds them so for every law.

Loops share a batch when their ``batch_key`` is equal: the same control period and RK4 step
count, plant form, law, network sizes and observer delay (the shapes and the branches of the
step). Everything else (gains, limits, dead-zones, plant constants, sensor, references, initial
state) is per run. Not batched (``unbatchable`` says why): a controller not built as the study
builds it (``StateEstimatingController``), the nodes' ``SafeguardedController``, and a joint
without a velocity sensor under ``velocity_source: measured`` (the scalar run refuses it).
"""
from __future__ import annotations

from typing import Hashable, List, Optional, Sequence

import numpy as np

from ..control_law import ControlLaw, OracleInverse
from ..model import NormalizedPlant, PhysicalPlant, advance, substeps
from ..observer import StateEstimatingController
from ..operations import column
from ..reference import Reference, ReferenceSample
from ..safeguard import SafeguardedController
from ..simulation import (DIVERGENCE_LIMIT, PlantSetup, SimulationResult, control_instant,
                          period_ns, run_metrics)
from .plant import BatchActuator, BatchDeadZone, BatchSensor, batch_plant

BATCH_KEYS = ('t', 'e1', 'u', 'v', 'u_dl')     # what the metrics and the compensation use


def unbatchable(setup: PlantSetup, controller) -> Optional[str]:
    """Why ``simulate_batch`` cannot run this loop; None if it can."""
    if not isinstance(controller, StateEstimatingController):
        return 'the controller is not a StateEstimatingController (as the study builds it)'
    law = controller.law
    if isinstance(law, SafeguardedController):
        return "the nodes' SafeguardedController (its reset and PD step are not batched)"
    if isinstance(law, OracleInverse):
        law = law.law
    if not isinstance(law, ControlLaw):
        return f'an unknown law {type(law).__name__}'
    if not isinstance(setup.plant, (NormalizedPlant, PhysicalPlant)):
        return f'an unknown plant {type(setup.plant).__name__}'
    if controller.observer is None and not setup.sensor.velocity_measured:
        return 'no velocity sensor under velocity_source measured (the scalar run refuses it)'
    return None


def batchable(setup: PlantSetup, controller) -> bool:
    """Whether ``simulate_batch`` can run this loop (``unbatchable`` says why not)."""
    return unbatchable(setup, controller) is None


def batch_key(setup: PlantSetup, controller, control_rate: float) -> Optional[Hashable]:
    """Loops of equal keys can run in one batch; None for a loop that cannot be batched."""
    if not batchable(setup, controller):
        return None
    law = controller.law
    adaptive: ControlLaw = law.law if isinstance(law, OracleInverse) else law
    period = period_ns(control_rate)
    observer = controller.observer
    return (period, substeps(period / 1e9, setup.integration_step),
            isinstance(setup.plant, PhysicalPlant), isinstance(law, OracleInverse), adaptive.kind,
            adaptive.structure.hidden_dynamics, adaptive.structure.hidden_compensator,
            None if observer is None else observer.settings.delay,
            controller.intended is not None)


def batch_compatible(setups: Sequence[PlantSetup], controllers: Sequence,
                     control_rate: float) -> bool:
    """Whether ``simulate_batch`` can run these loops together: one batch key, not None."""
    keys = {batch_key(s, c, control_rate) for s, c in zip(setups, controllers)}
    return len(keys) == 1 and None not in keys


def stacked_controller(controllers: Sequence[StateEstimatingController]
                       ) -> StateEstimatingController:
    """The B controllers as one, over ``operations.Runs`` (they must be batch compatible)."""
    laws = [c.law for c in controllers]
    if isinstance(laws[0], OracleInverse):
        law = OracleInverse.stacked(laws, BatchDeadZone([o.deadzone for o in laws]))
    else:
        law = ControlLaw.stacked(laws, estimate_output=controllers[0].observer is not None)
    return StateEstimatingController.stacked(controllers, law)


def within(limit: float, *row) -> np.ndarray:
    """Per run whether every value of the row is finite and of magnitude below ``limit``.

    ``abs(x) < limit`` is False for NaN and inf: it is ``simulate``'s test; the largest magnitude
    of a run (NaN if any is) stands for all.
    """
    scalars_ok = all(abs(x) < limit for x in row if not isinstance(x, np.ndarray))
    magnitudes = np.array([x for x in row if isinstance(x, np.ndarray)])
    return (np.abs(magnitudes, out=magnitudes).max(axis=0) < limit) & scalars_ok


def simulate_batch(setups: Sequence[PlantSetup], controllers: Sequence,
                   references: Sequence[Reference], control_rate: float, duration: float,
                   divergence_limit: float = DIVERGENCE_LIMIT) -> List[SimulationResult]:
    """Run B closed loops together: per run the result ``simulate`` gives.

    The loops must be ``batch_compatible``. The traces hold BATCH_KEYS only (what the metrics
    use), the adaptive state is not sampled. A diverged run's plant is held at rest from then on
    (its row ended there), so that its numbers cannot overflow the others' ``math`` calls.
    """
    if not batch_compatible(setups, controllers, control_rate):
        reasons = {unbatchable(s, c) for s, c in zip(setups, controllers)} - {None}
        raise ValueError('simulate_batch: ' + (', '.join(sorted(reasons)) or 'loops of '
                         'different batch keys (batch.batch_key)'))
    period = period_ns(control_rate)
    dt = period / 1e9
    steps = int(round(duration * 1e9 / period))
    batch = len(setups)
    plant = batch_plant([s.plant for s in setups])
    actuator = BatchActuator([s.actuator for s in setups])
    sensor = BatchSensor([s.sensor for s in setups])
    controller = stacked_controller(controllers)
    max_step = setups[0].integration_step
    y1, y2 = column(s.initial_state[0] for s in setups), column(s.initial_state[1] for s in setups)
    times = np.zeros(steps)                                 # every run's t
    trace = {key: np.zeros((steps, batch)) for key in BATCH_KEYS[1:]}
    done = np.full(batch, steps)
    diverged_at: List[Optional[float]] = [None] * batch
    alive = np.ones(batch, dtype=bool)
    clamped = np.zeros(batch, dtype=int)
    same_reference = all(r == references[0] for r in references)
    with np.errstate(over='ignore', invalid='ignore', divide='ignore'):
        for k in range(steps):
            t = control_instant(k, period)
            ref = references[0].sample(t) if same_reference \
                else ReferenceSample(*(column(x) for x in zip(*(r.sample(t) for r in references))))
            measured, velocity = sensor.measure(k, y1, y2)
            out = controller.step(measured, velocity, ref, dt)
            v = actuator.output(out.u)
            e1 = y1 - ref[0]
            ok = within(divergence_limit, t, y1, y2, ref[0], ref[1], e1, out.u, v, out.r,
                        out.u_dc, out.u_dl, out.u_dr, out.g_hat, measured, out.sigma)
            if not ok.all():
                for i in np.nonzero(alive & ~ok)[0]:
                    diverged_at[i] = t
                    done[i] = k
                alive &= ok
            times[k] = t
            trace['e1'][k] = e1
            trace['u'][k] = out.u
            trace['v'][k] = v
            trace['u_dl'][k] = out.u_dl
            if plant.physical:
                clamped += plant.pressure_clamped(v) & alive
            if alive.all():
                y1, y2 = advance(plant, (y1, y2), v, t, dt, max_step)
            else:
                y1, y2 = advance(plant, (y1, y2), np.where(alive, v, 0.0), t, dt, max_step)
                y1, y2 = np.where(alive, y1, 0.0), np.where(alive, y2, 0.0)
    with np.errstate(over='ignore', invalid='ignore'):      # the weights of a diverged run
        every_norms = controller.norms()
    for key in BATCH_KEYS[1:]:          # a run's samples contiguous, one key at a time
        trace[key] = np.ascontiguousarray(trace[key].T)
    results = []
    for i, norms in enumerate(every_norms):
        m = int(done[i])
        run_trace = {'t': times[:m], **{key: trace[key][i, :m] for key in BATCH_KEYS[1:]}}
        metrics = run_metrics(run_trace, norms, diverged_at[i], m, period, divergence_limit)
        results.append(SimulationResult(run_trace, metrics, {}, int(clamped[i])))
    return results
