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

"""The batched core: many closed loops at once, each bit-identical to its scalar simulate().

For every law and preset a sweep can draw, on both plant forms, with a command limit, a noisy
quantized late sensor and the observer: five loops of 3 s (3000 steps) run one by one with
``simulate`` and together with ``simulate_batch`` give the same traces (``np.array_equal``) and
the same metrics (``==``). The fifth (k = 1000, no limit) diverges, but under PD on the
physical joint (the muscles' clamped pressures bound its torque); the paper's preset, unstable
at 1 kHz, diverges in the fourth too.
"""
import dataclasses
from typing import Dict, List, Tuple

import numpy as np
import pytest

from pm_joint_ros.core import sweep_runs
from pm_joint_ros.core.batch.simulation import (BATCH_KEYS, batch_compatible, batch_key,
                                                simulate_batch, unbatchable)
from pm_joint_ros.core.control_law import ControlLaw
from pm_joint_ros.core.deadzone_inverse import AdaptiveDeadZoneInverse, InverseGains
from pm_joint_ros.core.observer import StateEstimatingController
from pm_joint_ros.core.operations import dot_last, dot_rows
from pm_joint_ros.core.parameters import build_plant, build_reference
from pm_joint_ros.core.safeguard import SafeguardedController
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.simulation import simulate
from pm_joint_ros.core.study_runs import controller_for
from pm_joint_ros.core.uncertainty import load_uncertainty_set

SECONDS = 3.0
NOISY_SENSOR = {'position_resolution': 1e-4, 'position_noise': 2e-5, 'sensor_seed': 3,
                'measurement_delay': 2}
Variant = Tuple[Dict[str, object], Dict[str, object]]      # plant values, controller values
# five loops that differ in what the batch carries per run: dead-zone, plant constants, input
# and command limits, disturbance, initial state, gains, initial weights, NN1's bound (the
# second: 0.3, below the initial 0.35, so that it binds from the start), reference, sensor;
# the last diverges
NORMALIZED: Tuple[Variant, ...] = (
    ({}, {}),
    ({'deadzone_lower': -4.5, 'deadzone_upper': 1.5, 'slope_lower': 0.6, 'slope_upper': 1.4},
     {'alpha': 0.2, 'initialization': 'random', 'seed': 4, 'va_max': 0.3}),
    ({'b0': 3.0, 'd1': 0.88, 'd2': 0.3, 'input_limit': 40.0, 'initial_position': 0.5},
     {'reference_amplitude': 0.5, 'command_limit': 0.0}),
    ({'disturbance_amplitude': 0.0, 'disturbance_frequency': 2.0, 'initial_velocity': 1.0,
      **NOISY_SENSOR}, {'k': 6.0}),
    ({'input_limit': 0.0}, {'k': 1000.0, 'command_limit': 0.0}),
)
PHYSICAL: Tuple[Variant, ...] = (
    ({}, {}),
    ({'deadzone_lower': -4.5, 'deadzone_upper': 1.5, 'slope_lower': 0.6, 'slope_upper': 1.4,
      'inertia': 0.5}, {'alpha': 0.2, 'reference': 'multisine', 'va_max': 0.3}),
    ({'damping': 0.3, 'k0': 15000.0, 'radius': 0.02, 'initial_position': 0.5,
      'input_limit': 6.0}, {'command_limit': 6.0, 'reference_amplitude': 0.5}),
    ({'disturbance_amplitude': 0.0, **NOISY_SENSOR}, {'k': 6.0, 'zeta_max': 0.0}),
    ({'input_limit': 0.0}, {'k': 1000.0, 'command_limit': 0.0}),
)
# the encoder's own sensor in every run (one delay, every angle quantized)
ONE_SENSOR: Tuple[Variant, ...] = NORMALIZED[:3] + (
    ({'disturbance_amplitude': 0.0, 'disturbance_frequency': 2.0, 'initial_velocity': 1.0},
     {'k': 6.0}),) + NORMALIZED[4:]
# (scenario, the study's controller, variants): every law, every preset, both plants, the valve
# with its command limit, the encoder with the observer (and its second observer)
CASES = (
    ('case1_deadzone', 'adaptive_nn:default', NORMALIZED),
    ('case1_deadzone', 'adaptive_nn:paper', NORMALIZED),
    ('case1_deadzone', 'pd:default', NORMALIZED),
    ('case1_deadzone', 'nn_no_compensator:default', NORMALIZED),
    ('case1_deadzone', 'oracle_inverse:default', NORMALIZED),
    ('case1_deadzone', 'adaptive_inverse:inverse', NORMALIZED),
    ('case1_valve', 'adaptive_inverse:inverse_valve', NORMALIZED),
    ('case1_encoder', 'adaptive_inverse:inverse_observer', NORMALIZED),
    ('case1_encoder', 'adaptive_inverse:inverse_observer',
     tuple((p, {**c, 'observer_inverse_from_intended': True}) for p, c in NORMALIZED)),
    ('case1_encoder', 'adaptive_nn:default', NORMALIZED),
    ('case1_encoder', 'adaptive_inverse:inverse_observer', ONE_SENSOR),
    ('physical', 'adaptive_nn:default', PHYSICAL),
    ('physical', 'pd:default', PHYSICAL),
    ('physical', 'nn_no_compensator:default', PHYSICAL),
    ('physical', 'oracle_inverse:default', PHYSICAL),
    ('physical', 'adaptive_inverse:inverse_valve', PHYSICAL),
)


# the runs that diverge: the fifth, but where said
DIVERGING = {('case1_deadzone', 'adaptive_nn:paper'): [3, 4], ('physical', 'pd:default'): []}


def loops(name: str, controller: str, variants: Tuple[Variant, ...]):
    """The scenarios of the variants and their controllers (the values over the preset's)."""
    base = load_scenario(scenario_path(name))
    scenarios = [dataclasses.replace(base, plant={**base.plant, **plant},
                                     controller={**base.controller, **values})
                 for plant, values in variants]
    return scenarios, [controller_for(s, controller, values)
                       for s, (_, values) in zip(scenarios, variants)]


def scalar_and_batched(name: str, controller: str, variants: Tuple[Variant, ...]):
    scenarios, controllers = loops(name, controller, variants)
    rate = scenarios[0].control_rate
    scalar = [simulate(build_plant(s.plant), c, build_reference(s.controller), rate, SECONDS)
              for s, c in zip(scenarios, controllers)]
    _, controllers = loops(name, controller, variants)
    batched = simulate_batch([build_plant(s.plant) for s in scenarios], controllers,
                             [build_reference(s.controller) for s in scenarios], rate, SECONDS)
    return scalar, batched


@pytest.mark.parametrize('name, controller, variants', CASES,
                         ids=[f'{n}-{c}' + ('-intended' if 'observer_inverse_from_intended' in
                                            v[0][1] else '') + ('-one-sensor' if v is ONE_SENSOR
                                                                else '') for n, c, v in CASES])
def test_five_batched_loops_equal_their_scalar_runs_bit_for_bit_the_diverging_one_too(
        name, controller, variants):
    scalar, batched = scalar_and_batched(name, controller, variants)
    for i, (s, b) in enumerate(zip(scalar, batched)):
        for key in BATCH_KEYS:
            assert np.array_equal(b.trace[key], s.trace[key]), (i, key)
        assert b.metrics == s.metrics, i
        assert b.pressure_clamped_steps == s.pressure_clamped_steps, i
    diverging = DIVERGING.get((name, controller), [4])
    assert [i for i, s in enumerate(scalar) if s.metrics['diverged']] == diverging
    assert all(len(s.trace['t']) == 3000 for i, s in enumerate(scalar) if i not in diverging)


def test_the_physical_runs_clamp_a_pressure_and_the_noisy_sensor_changes_the_run():
    scalar, batched = scalar_and_batched('physical', 'adaptive_nn:default', PHYSICAL)
    assert [b.pressure_clamped_steps for b in batched][:4] == \
        [s.pressure_clamped_steps for s in scalar][:4]
    assert max(s.pressure_clamped_steps for s in scalar) > 0
    exact, _ = scalar_and_batched('physical', 'adaptive_nn:default', (
        ({'disturbance_amplitude': 0.0}, {'k': 6.0, 'zeta_max': 0.0}),))
    assert not np.array_equal(exact[0].trace['u'], scalar[3].trace['u'])


def test_a_sweep_chunk_batches_each_batch_key_and_gives_the_rows_of_its_scalar_runs(tmp_path):
    path = tmp_path / 'sweep.yaml'
    path.write_text('scenario: physical\ncontroller: adaptive_nn:default\ncount: 3\nseed: 2\n'
                    'duration: 1.0\nparameters:\n  hidden_dynamics: {grid: [11, 7]}\n'
                    '  inertia: {scale_uniform: [0.7, 1.3]}\n'
                    '  position_noise: {uniform: [0.0, 1.0e-4]}\n')
    uset = load_uncertainty_set(path)
    ids = list(range(uset.runs))
    drawn = [uset.scenario_of(i) for i in ids]
    keys = {batch_key(build_plant(s.plant), controller_for(s, uset.controller, o),
                      s.control_rate) for s, o in drawn}
    assert len(keys) == 2 and uset.runs == 6                    # two network sizes
    assert sweep_runs.run_chunk(uset, ids) == sweep_runs.run_chunk(uset, ids, batched=False)


def test_unbatchable_names_what_is_not_batched_and_keys_separate_what_cannot_share():
    scenario = load_scenario(scenario_path('case1_encoder'))
    setup = build_plant(scenario.plant)
    observed = controller_for(scenario, 'adaptive_inverse:inverse_observer')
    assert unbatchable(setup, observed) is None
    measured = controller_for(scenario, 'adaptive_inverse:inverse_observer',
                              {'velocity_source': 'measured'})
    assert 'no velocity sensor' in unbatchable(setup, measured)
    law = ControlLaw()
    assert 'StateEstimatingController' in unbatchable(setup, law)
    assert 'SafeguardedController' in unbatchable(
        setup, StateEstimatingController(SafeguardedController(law)))
    case1 = load_scenario(scenario_path('case1_deadzone'))
    plant = build_plant(case1.plant)
    assert batch_compatible([plant] * 2, [controller_for(case1, 'adaptive_nn:default'),
                                          controller_for(case1, 'adaptive_nn:paper')], 1000.0)
    different: List = [controller_for(case1, 'adaptive_nn:default'),
                       controller_for(case1, 'nn_no_compensator:default')]
    assert not batch_compatible([plant] * 2, different, 1000.0)
    with pytest.raises(ValueError, match='batch key'):
        simulate_batch([plant] * 2, different, [build_reference(case1.controller)] * 2,
                       1000.0, 0.1)


def test_the_inverses_update_of_b_runs_gives_each_run_the_bits_of_its_own_update():
    # the update divides by 1 + (r / r_n)^2: of a float, ** 2 is libm's pow, which differs from
    # the product (an array's ** 2) in the last bit on about 1 in 1000 ratios
    gains = InverseGains(rate_breakpoint=1000.0, rate_slope=1.0, smoothing=0.05,
                         branch_filter=0.02, normalization=0.01)
    rng = np.random.default_rng(5)
    v = rng.uniform(-3.0, 3.0, 20000)
    r = gains.normalization * rng.choice([-1.0, 1.0], 20000) * 10.0 ** rng.uniform(-2, 2, 20000)
    inverses = [AdaptiveDeadZoneInverse() for _ in v]
    batch = AdaptiveDeadZoneInverse.stacked(inverses)
    batch.command(v, [gains] * len(v), 0.001)
    batch.update(r, [gains] * len(v), 0.001)
    for inverse, v_i, r_i in zip(inverses, v, r):
        inverse.command(float(v_i), gains, 0.001)
        inverse.update(float(r_i), gains, 0.001)
    assert np.array_equal(np.stack([inverse.phi for inverse in inverses]), batch.phi)


@pytest.mark.parametrize('terms', range(1, 13))
def test_the_dot_of_b_rows_gives_each_row_the_bits_of_its_own_dot(terms):
    # signed zeros, infinities and NaN among ordinary numbers of wide range, 4000 rows
    rng = np.random.default_rng(terms)
    special = np.array([-0.0, 0.0, np.inf, -np.inf, np.nan, 1e308, -1e-320])
    a = rng.standard_normal((4000, terms)) * np.exp(5.0 * rng.standard_normal((4000, terms)))
    a = np.where(rng.random(a.shape) < 0.2, rng.choice(special, a.shape), a)
    b = np.where(rng.random(a.shape) < 0.2, -0.0, rng.standard_normal(a.shape))
    with np.errstate(all='ignore'):
        rows, each = dot_rows(a, b), np.array([dot_last(x, y) for x, y in zip(a, b)])
    assert np.array_equal(rows, each, equal_nan=True)
    finite = ~np.isnan(each)
    assert np.array_equal(np.signbit(rows[finite]), np.signbit(each[finite]))
