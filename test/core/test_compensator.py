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

"""The adaptive dead-zone inverse (law adaptive_inverse, preset inverse) compensates.

Closed-loop bars at 1 kHz over 20 s, steady state t >= 5 s: rms_e1_ss <= 1e-4 rad on the paper's
two dead-zone scenarios, tv_u_ss <= 5 V/s, corr(u_dl, eta) >= 0.9, |u| <= 12 V after 1 s (the
valve limit of physical.yaml; the paper's scenarios have none); without dead-zone no worse than
nn_no_compensator; the first 3 random dead-zones of the study's seed 1 on both plants within
2e-4 rad and 10 V/s.
"""
import dataclasses
import math

import pytest

from pm_joint_ros import study
from pm_joint_ros.core.control_law import PRESETS, ControlLaw, Law
from pm_joint_ros.core.deadzone import DeadZone
from pm_joint_ros.core.deadzone_inverse import (AdaptiveDeadZoneInverse, InverseBounds,
                                                InverseGains)
from pm_joint_ros.core.reference import ReferenceSample

from scenario_runs import run_cache

TAU = 0.02
GAINS = InverseGains(rate_breakpoint=1000.0, rate_slope=1.0, smoothing=0.05, branch_filter=TAU,
                     normalization=0.01)


def test_with_the_true_parameters_the_inverse_is_exact_on_both_branches():
    zone = DeadZone(-3.0, 4.0, slope_lower=0.8, slope_upper=1.5)
    inverse = AdaptiveDeadZoneInverse()
    inverse.phi[:] = (4.0, 1 / 1.5, -3.0, 1 / 0.8)
    for v in (2.0, -1.5):
        inverse.reset()
        inverse.phi[:] = (4.0, 1 / 1.5, -3.0, 1 / 0.8)
        u = inverse.command(v, GAINS, TAU)       # dt = tau: v_f = v at once
        assert zone.output(u) == pytest.approx(v, abs=1e-12)


def test_initial_estimate_is_breakpoints_0_and_the_steepest_prior_slope():
    inverse = AdaptiveDeadZoneInverse(InverseBounds(slope_min=0.25, slope_max=2.0))
    assert inverse.phi.tolist() == [0.0, 0.5, 0.0, 0.5]
    assert inverse.command(3.0, GAINS, TAU) == pytest.approx(1.5)    # 0 + 3 / 2


def test_one_update_step_is_minus_dt_gamma_r_psi_over_1_plus_r_over_rn_squared():
    inverse = AdaptiveDeadZoneInverse()
    inverse.command(2.0, GAINS, TAU)            # psi = [1, 2, 0, 0] (s = 1 - 1e-35)
    inverse.update(-0.01, GAINS, 1e-3)          # n = 1 + (0.01 / 0.01)^2 = 2
    scale = 1e-3 * 0.01 / 2.0
    assert inverse.phi == pytest.approx([scale * 1000.0, 0.5 + scale * 1.0 * 2.0, 0.0, 0.5],
                                        abs=1e-15)


def test_projection_keeps_every_estimate_in_the_prior_box():
    fast = dataclasses.replace(GAINS, rate_breakpoint=1e7, rate_slope=1e6)   # steps of 50, 25
    inverse = AdaptiveDeadZoneInverse(InverseBounds(0.25, 2.0, 20.0))
    for r, v in ((0.01, 5.0), (-0.01, -5.0)):  # breakpoints pushed towards 0, slopes steeper
        inverse.command(v, fast, TAU)
        inverse.update(r, fast, 1e-3)
    assert inverse.phi.tolist() == [0.0, 0.5, 0.0, 0.5]      # b_r >= 0 >= b_l, q >= 1/2
    for r, v in ((-0.01, 5.0), (0.01, -5.0)):
        inverse.command(v, fast, TAU)
        inverse.update(r, fast, 1e-3)
    assert inverse.phi.tolist() == [20.0, 4.0, -20.0, 4.0]   # |b| <= 20, q <= 1/0.25


def test_adaptive_inverse_reports_u_dl_so_that_10_holds():
    c = ControlLaw(PRESETS['inverse'], law=Law.ADAPTIVE_INVERSE)
    out = c.step(0.5, -0.2, ReferenceSample(0.3, 0.1, -0.4), 1e-3)
    assert out.u == pytest.approx(out.u_dc - out.u_dl + out.u_dr)     # (10)
    assert out.u_dl != 0.0 and math.isfinite(out.u)


def test_inverse_preset_differs_from_default_only_in_alpha():
    assert PRESETS['inverse'] == dataclasses.replace(PRESETS['default'], alpha=0.12)


def without_deadzone(scenario):
    zone = {'deadzone_lower': 0.0, 'deadzone_upper': 0.0, 'slope_lower': 1.0, 'slope_upper': 1.0}
    return dataclasses.replace(scenario, name=scenario.name + '_without',
                               plant={**scenario.plant, **zone})


RANDOM = study.random_deadzone_scenarios(20, 1)
FIRST_RANDOM = [s for s in RANDOM if s.name[-2:] in ('00', '01', '02')]


@pytest.fixture(scope='module')
def runs(scenarios):
    """``get(name, controller)``: the study's row of a 20 s run, each run computed once."""
    every = {**scenarios, **{s.name: s for s in FIRST_RANDOM}}
    every.update({f'{n}_without': without_deadzone(scenarios[n])
                  for n in ('case1_deadzone', 'case2_deadzone')})
    result = run_cache(every, 20.0)

    def get(name, controller):
        scenario = every[name]
        return study.row(scenario, controller, scenario.control_rate, 20.0,
                         result(name, controller))
    return get


@pytest.mark.parametrize('name', ['case1_deadzone', 'case2_deadzone'])
def test_adaptive_inverse_meets_the_bars_on_the_papers_dead_zone(runs, name):
    row = runs(name, 'adaptive_inverse:inverse')
    assert not row['diverged']
    assert row['rms_e1_ss'] <= 1e-4
    assert row['tv_u_ss'] <= 5.0
    assert row['corr_udl_eta'] >= 0.9
    assert row['max_u_after_1s'] <= 12.0


@pytest.mark.parametrize('name', ['case1_deadzone', 'case2_deadzone'])
def test_with_dead_zone_adaptive_inverse_tracks_as_well_as_the_oracle_and_as_without(runs, name):
    with_zone = runs(name, 'adaptive_inverse:inverse')['rms_e1_ss']
    assert with_zone <= runs(name, 'oracle_inverse:default')['rms_e1_ss']
    assert with_zone <= runs(f'{name}_without', 'adaptive_inverse:inverse')['rms_e1_ss']


def test_without_dead_zone_adaptive_inverse_is_no_worse_than_nn_no_compensator(runs):
    inverse = runs('case1_no_deadzone', 'adaptive_inverse:inverse')
    without = runs('case1_no_deadzone', 'nn_no_compensator:default')
    assert inverse['rms_e1_ss'] <= without['rms_e1_ss']
    assert inverse['tv_u_ss'] <= 5.0


@pytest.mark.parametrize('name', [s.name for s in FIRST_RANDOM])
def test_the_first_three_random_dead_zones_of_seed_1_are_within_2e_4_rad_and_10_per_s(
        runs, name):
    row = runs(name, 'adaptive_inverse:inverse')
    assert row['rms_e1_ss'] <= 2e-4 and row['tv_u_ss'] <= 10.0


def test_random_dead_zones_are_seeded_and_within_the_study_ranges():
    again = study.random_deadzone_scenarios(20, 1)
    assert len(RANDOM) == 40 and [s.plant for s in RANDOM] == [s.plant for s in again]
    for s in RANDOM:
        for key, (low, high) in study.RANDOM_RANGES.items():
            assert low <= s.plant[key] <= high
    assert RANDOM[0].plant['deadzone_lower'] == RANDOM[20].plant['deadzone_lower']
    assert (RANDOM[0].plant['b0'], RANDOM[20].plant['b0']) == (2.0, 3.0)
