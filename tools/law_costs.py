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

"""What a change to the law costs: the scalar step and the batched runs of the tree it runs from.

    PYTHONPATH=TREE .venv/bin/python tools/law_costs.py [--repeats 7] [--runs 100] [--seconds 2]
    PYTHONPATH=TREE .venv/bin/python tools/law_costs.py --only SCENARIO:LAW --steps N [--runs B]

Prints one JSON line: per case the median over repeats of the scalar step (us, on a recorded
closed loop's states) and of a batched chunk of random dead-zones on one core (run-steps per
second), and the floor of the step: the numpy calls the paper's law makes per step (NN1's and
NN2's products and sigmoids), alone. Run it from two checkouts in turn, several times, to
compare a change with the tree before it (docs/benchmarks.md). With ``--only`` it just makes N
steps of one case (LAW ``node``: the node's chain; with ``--runs B`` the study's controller of
that name stacked over B runs, as a sweep's batch), for an instruction count: run it under
valgrind's callgrind with N and with a smaller N, and divide the difference.
"""
import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from pm_joint_ros.benchmarks.harness import law_floor_us
from pm_joint_ros.core.parameters import (build_controller, build_estimating_controller,
                                          build_reference)
from pm_joint_ros.core.safeguard import SafeguardedController
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.study_runs import run as study_run
from pm_joint_ros.core.sweep_runs import run_chunk
from pm_joint_ros.core.uncertainty import Distribution, UncertaintySet

# (scenario, law): the law alone; 'node': the node's chain (observer, safeguard, law)
STEP_CASES = (('case1_deadzone', 'adaptive_nn'), ('case1_deadzone', 'adaptive_inverse'),
              ('case1_deadzone', 'pd'), ('case1_encoder', 'node'))
BATCH_CASES = (('case1_deadzone', 'adaptive_inverse:inverse'),
               ('case1_deadzone', 'adaptive_nn:default'), ('physical_encoder', 'file'))
DEADZONES = (('deadzone_lower', (-5.0, -1.0)), ('deadzone_upper', (1.0, 6.0)),
             ('slope_lower', (0.5, 1.5)), ('slope_upper', (0.5, 1.5)))


def step_us(name: str, law: str, repeats: int, seconds: float) -> float:
    scenario = load_scenario(scenario_path(name))
    trace = study_run(scenario, 'file', seconds).trace
    reference = build_reference(scenario.controller)
    refs = [reference.sample(t) for t in trace['t']]
    y1, y2 = trace['y1'].tolist(), trace['y2'].tolist()
    dt = 1.0 / scenario.control_rate
    values = scenario.controller if law == 'node' else {**scenario.controller, 'law': law}
    times = []
    for _ in range(repeats):
        law_ = build_controller(values)
        controller = build_estimating_controller(values, SafeguardedController(law_)) \
            if law == 'node' else law_
        start = time.perf_counter()
        for k in range(len(y1)):
            controller.step(y1[k], y2[k], refs[k], dt)
        times.append((time.perf_counter() - start) / len(y1) * 1e6)
    return float(np.median(times))


def batched_run_steps(name: str, controller: str, repeats: int, runs: int,
                      seconds: float) -> float:
    scenario = load_scenario(scenario_path(name))
    uset = UncertaintySet(Path('law_costs'), scenario, controller, runs, 1, seconds, {},
                          tuple(Distribution(n, 'uniform', r) for n, r in DEADZONES))
    steps = int(round(seconds * scenario.control_rate))
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        run_chunk(uset, list(range(runs)))
        rates.append(runs * steps / (time.perf_counter() - start))
    return float(np.median(rates))


def only_steps(case: str, steps: int, runs: int) -> None:
    """``steps`` control steps of one case on a sine reference (one run, or B stacked)."""
    from pm_joint_ros.core.reference import ReferenceSample
    name, law = case.split(':', 1)
    scenario = load_scenario(scenario_path(name))
    values = scenario.controller if law == 'node' else {**scenario.controller, 'law': law}
    if runs > 1:
        angles = [0.01 * k for k in range(steps)]
        from pm_joint_ros.core.batch.simulation import stacked_controller
        from pm_joint_ros.core.study_runs import controller_for
        controller = stacked_controller([controller_for(scenario, law) for _ in range(runs)])
        offsets = np.linspace(-0.1, 0.1, runs)
        for angle in angles:
            controller.step(offsets, 0.0 * offsets, ReferenceSample(angle, 0.1, 0.0), 1e-3)
        return
    law_ = build_controller(values)
    controller = build_estimating_controller(values, SafeguardedController(law_)) \
        if law == 'node' else law_
    for k in range(steps):
        t = k * 1e-3
        controller.step(0.5 * math.sin(t) + 1e-3, 0.5 * math.cos(t),
                        ReferenceSample(math.sin(t), math.cos(t), -math.sin(t)), 1e-3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=7)
    parser.add_argument('--runs', type=int, help='runs of a batch (default 100; --only: 1)')
    parser.add_argument('--seconds', type=float, default=2.0)
    parser.add_argument('--only', metavar='SCENARIO:LAW')
    parser.add_argument('--steps', type=int, default=2000)
    args = parser.parse_args()
    if args.only:
        only_steps(args.only, args.steps, args.runs or 1)
        return
    report = {'step_us': {f'{n}:{law}': step_us(n, law, args.repeats, args.seconds)
                          for n, law in STEP_CASES},
              'floor_us': law_floor_us(args.repeats, 2000),
              'batched_run_steps_per_s': {
                  f'{n}:{c}': batched_run_steps(n, c, max(1, args.repeats // 2),
                                                args.runs or 100, args.seconds)
                  for n, c in BATCH_CASES}}
    print(json.dumps(report))


if __name__ == '__main__':
    main()
