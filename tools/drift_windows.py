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

"""How a long offline run of a scenario's own controller changes, window by window.

    .venv/bin/python tools/drift_windows.py [SCENARIO] [--duration 200] [--set NAME=VALUE ...]

A line per window (edges 5, 20, 40, 60, 100, 140, 200 s, cut at the duration): RMS of e1 (true
angle), the total variation rate of u and of the parts of (10) that make it rough, the inverse's
``u_dl`` and the feedback ``K_r r``, how often the desired output ``u_dc + u_dr`` and the
actuator's output ``v`` change sign, and the means of ``||V_a||`` and ``zeta``. ``--set``
overrides the file's controller values (numbers). docs/actuator_sensor.md §8 quotes window
figures computed this way (default scenario: physical_encoder).
"""
import argparse
import sys
from typing import Dict, List, Tuple

import numpy as np

from pm_joint_ros.core.metrics import total_variation_rate
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.study_runs import FILE, run

EDGES = (5.0, 20.0, 40.0, 60.0, 100.0, 140.0, 200.0)


def windows(duration: float) -> List[Tuple[float, float]]:
    edges = [e for e in EDGES if e < duration] + [duration]
    return list(zip(edges[:-1], edges[1:]))


def sign_changes(values: np.ndarray, seconds: float) -> float:
    return np.count_nonzero(np.diff(np.sign(values)) != 0) / seconds


def overrides_of(pairs: List[str], known: Dict[str, object]) -> Dict[str, float]:
    values = {}
    for pair in pairs:
        name, _, value = pair.partition('=')
        if name not in known:
            raise SystemExit(f'drift_windows: {name!r} is not a controller value of the file')
        values[name] = float(value)
    return values


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('scenario', nargs='?', default='physical_encoder')
    parser.add_argument('--duration', type=float, default=200.0, help='simulated seconds')
    parser.add_argument('--set', action='append', default=[], metavar='NAME=VALUE')
    args = parser.parse_args()
    scenario = load_scenario(scenario_path(args.scenario))
    overrides = overrides_of(args.set, scenario.controller)
    result = run(scenario, FILE, args.duration, overrides=overrides)
    feedback_gain = float({**scenario.controller, **overrides}['feedback_gain'])
    trace, state = result.trace, result.adaptive_state
    print(f'{scenario.name}, {FILE} controller {overrides or ""}')
    print('window, s    rms_e1     tv_u  tv_u_dl  tv_Kr_r  sign changes/s: u_dc+u_dr    v  '
          '||V_a||  zeta')
    for start, end in windows(args.duration):
        w = (trace['t'] >= start) & (trace['t'] < end)
        ws = (state['t'] >= start) & (state['t'] < end)
        seconds, t = end - start, trace['t'][w]
        desired = trace['u_dc'][w] + trace['u_dr'][w]
        print(f'{start:5.0f}-{end:<5.0f} {np.sqrt(np.mean(trace["e1"][w] ** 2)):8.2e} '
              f'{total_variation_rate(t, trace["u"][w]):8.1f} '
              f'{total_variation_rate(t, trace["u_dl"][w]):8.1f} '
              f'{feedback_gain * total_variation_rate(t, trace["r"][w]):8.1f} '
              f'{sign_changes(desired, seconds):25.1f} '
              f'{sign_changes(trace["v"][w], seconds):5.1f} '
              f'{np.mean(state["norm_Va"][ws]):8.3g} '
              f'{np.mean(state["zeta"][ws]):5.3g}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
