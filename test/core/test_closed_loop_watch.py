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


"""Adapting only on a closed loop: the law held, its snapshot, the watch's verdicts."""
import numpy as np
import pytest

from pm_joint_ros.core.closed_loop_watch import ClosedLoopSettings, ClosedLoopWatch
from pm_joint_ros.core.control_law import PRESETS, ControlLaw, Law
from pm_joint_ros.core.model import advance
from pm_joint_ros.core.parameters import (build_controller, build_estimating_controller,
                                          build_plant, build_reference)
from pm_joint_ros.core.reference import ReferenceSample, Sine, rejoined
from pm_joint_ros.core.safeguard import SafeguardedController
from pm_joint_ros.core.scenarios import config_dir, load_scenario

MS = 1_000_000   # ns
REF = ReferenceSample(0.3, 0.1, -0.4)


def adapted(law: Law, steps: int = 50) -> ControlLaw:
    """A law after ``steps`` steps on a joint 0.2 rad off its reference."""
    c = ControlLaw(PRESETS['inverse'], law=law)
    for k in range(steps):
        c.step(0.5 + 1e-3 * k, -0.2, REF, 1e-3)
    return c


def adaptive_state(c: ControlLaw):
    inverse = None if c.deadzone_inverse is None else c.deadzone_inverse.phi.copy()
    return [c.v_a.copy(), c.v_b.copy(), c.w_b.copy(), c.zeta, inverse]


def same(a, b) -> bool:
    return all(x is y is None or np.array_equal(x, y) for x, y in zip(a, b))


@pytest.mark.parametrize('law', [Law.ADAPTIVE_NN, Law.ADAPTIVE_INVERSE])
def test_a_held_law_commands_as_the_adapting_one_and_changes_no_weight(law):
    held, adapting = adapted(law), adapted(law)
    before = adaptive_state(held)
    held.held = True
    assert held.step(0.6, 0.0, REF, 1e-3) == adapting.step(0.6, 0.0, REF, 1e-3)
    for k in range(20):
        held.step(0.6, -0.1 * k, REF, 1e-3)
        adapting.step(0.6, -0.1 * k, REF, 1e-3)
    assert same(adaptive_state(held), before)
    assert not same(adaptive_state(adapting), before)


@pytest.mark.parametrize('law', [Law.ADAPTIVE_NN, Law.ADAPTIVE_INVERSE])
def test_a_restored_snapshot_is_the_adaptive_state_it_was_taken_of(law):
    c = adapted(law)
    snapshot, at_snapshot = c.snapshot(), adaptive_state(c)
    for _ in range(30):
        c.step(0.9, 0.4, REF, 1e-3)
    assert not same(adaptive_state(c), at_snapshot)
    c.restore(snapshot)
    assert same(adaptive_state(c), at_snapshot)
    for _ in range(30):                        # the law adapts on its own copy
        c.step(0.9, 0.4, REF, 1e-3)
    c.restore(snapshot)
    assert same(adaptive_state(c), at_snapshot)


def stream(watch, start_ns, count, subscribers=1, writers=frozenset):
    """Serve ``count`` states 1 ms apart; the verdicts."""
    return [watch.state(start_ns + k * MS, subscribers, writers) for k in range(count)]


def old_plant():
    return {'old plant'}


def both_plants():
    return {'old plant', 'new plant'}


def test_a_stream_at_1_kHz_adapts_while_a_subscription_is_matched_and_never_restarts():
    watch = ClosedLoopWatch()
    verdicts = stream(watch, 0, 100) + stream(watch, 100 * MS, 10, subscribers=0)
    assert [v.adapts for v in verdicts] == [True] * 100 + [False] * 10
    assert not any(v.restart for v in verdicts) and watch.restarts == 0


@pytest.mark.parametrize('jump_ns, restarts', [(-5 * MS, True), (1500 * MS, True),
                                               (900 * MS, False)])
def test_stamps_back_or_more_than_restart_gap_1_s_forward_restart_the_same_writer_adapting(
        jump_ns, restarts):
    watch = ClosedLoopWatch(ClosedLoopSettings(restart_gap=1.0))
    stream(watch, 0, 10, writers=old_plant)
    verdict = watch.state(9 * MS + jump_ns, 1, old_plant)
    assert (verdict.restart, verdict.new_writer, verdict.adapts) == (restarts, False, True)


def test_a_state_after_the_nodes_state_timeout_restarts_within_restart_gap_1_s():
    # a plant started again at once: its first state 0.79 s after the old one's last
    watch = ClosedLoopWatch(ClosedLoopSettings(restart_gap=1.0))
    stream(watch, 0, 10, writers=old_plant)
    verdict = watch.state(9 * MS + 790 * MS, 1, both_plants, after_timeout=True)
    assert (verdict.restart, verdict.new_writer) == (True, True) and watch.restarts == 1


def test_a_new_writer_is_held_until_a_subscription_matches_after_the_old_stream():
    watch = ClosedLoopWatch()
    stream(watch, 0, 10, subscribers=2, writers=old_plant)      # the plant and a recorder
    watch.subscribers(2)                         # the dead plant's subscription lingers
    first = watch.state(3000 * MS, 2, both_plants)
    assert (first.restart, first.new_writer, first.adapts) == (True, True, False)
    assert not any(v.adapts for v in stream(watch, 3001 * MS, 50, subscribers=2))
    watch.subscribers(3)                         # the new plant's subscription
    assert all(v.adapts for v in stream(watch, 3051 * MS, 5, subscribers=3))


def test_a_new_plants_subscription_matched_before_its_first_state_counts():
    watch = ClosedLoopWatch()
    stream(watch, 0, 10, writers=old_plant)
    watch.subscribers(2)
    assert watch.state(3000 * MS, 2, both_plants).adapts


def test_in_lockstep_a_plant_started_again_restarts_and_is_never_held():
    watch = ClosedLoopWatch(lockstep=True)
    stream(watch, 0, 10, subscribers=0, writers=old_plant)
    verdict = watch.state(0, 0, both_plants)
    assert (verdict.restart, verdict.new_writer, verdict.adapts) == (True, True, True)


@pytest.mark.parametrize('error, tracked', [(5e-3, True), (2e-2, False)])
def test_a_second_of_adapting_within_tracked_error_1e_2_rad_tracks(error, tracked):
    watch = ClosedLoopWatch()
    ends = [watch.tracked(k * MS, error * (-1) ** k, True) for k in range(1001)]
    assert ends == [False] * 1000 + [tracked]


def test_a_held_state_breaks_the_tracking_block():
    watch = ClosedLoopWatch()
    ends = [watch.tracked(k * MS, 1e-3, k != 500) for k in range(1502)]
    assert not any(ends[:1501]) and ends[1501]     # the block started again at 501 ms


def test_a_rejoined_reference_starts_at_the_state_and_is_its_base_from_40_time_constants():
    base = Sine(1.0, 1.0, 0.0, 0.0)
    joined = rejoined(base, 3.0, 1.0, 0.0, 0.5)
    start = joined.sample(3.0)
    assert (start.position, start.velocity) == pytest.approx((1.0, 0.0), abs=1e-12)
    assert joined.sample(2.0) == base.sample(2.0)           # before its start: the base
    assert joined.sample(3.0 + 40 * 0.5) == base.sample(3.0 + 40 * 0.5)
    h = 1e-6           # the derivatives are those of the position
    for t in (3.1, 3.7, 5.0):
        before, at, after = (joined.sample(t + d) for d in (-h, 0.0, h))
        assert at.velocity == pytest.approx((after.position - before.position) / (2 * h),
                                            abs=1e-6)
        assert at.acceleration == pytest.approx((after.velocity - before.velocity) / (2 * h),
                                                abs=1e-6)
    assert rejoined(joined, 9.0, 0.0, 0.0, 0.5).base is base     # joined again from its base
    assert rejoined(base, 3.0, 1.0, 0.0, 0.0) is base             # time constant 0: none


RATE = 500.0


def restarted_case1_valve(rejoin: float, stall: float, gap: float = 3.0):
    """RMS of e1 in 10-15 s after a restart of case1_valve's plant, as the node does it.

    The plant runs 12 s and is gone for ``gap`` s; the new one starts at its initial state. The
    controller restores the state that last tracked and joins the reference (``rejoin``) from the
    new plant's first state; 0.3 s later the loop stalls for ``stall`` s (no state, no command):
    the plant holds the last command 0.5 s (its command_timeout), then has 0 V.
    """
    scenario = load_scenario(config_dir() / 'case1_valve.yaml')
    plant_values, controller_values = dict(scenario.plant), dict(scenario.controller)
    setup = build_plant(plant_values)
    law = SafeguardedController(build_controller(controller_values))
    controller = build_estimating_controller(controller_values, law)
    reference = build_reference(controller_values)
    watch = ClosedLoopWatch()
    dt, steps = 1.0 / RATE, int(round(12.0 * RATE))
    state, tracked, u, e1 = setup.initial_state, None, 0.0, []
    for k in range(steps + int(round(15.0 * RATE))):
        if k == steps:                                  # the new plant's first state
            t0 = k * dt + gap
            state, u = setup.initial_state, 0.0
            controller.reset()
            law.adaptive.restore(tracked)
            reference = rejoined(reference, t0, state[0], state[1], rejoin)
        t = k * dt + (gap if k >= steps else 0.0)
        since = t - t0 if k >= steps else -1.0
        if not 0.3 <= since < 0.3 + stall:
            out = controller.step(state[0], state[1], reference.sample(t), dt)
            if watch.tracked(int(t * 1e9), out.e1, True):
                tracked = law.adaptive.snapshot()
            u = out.u
        elif since >= 0.8:
            u = 0.0
        if since >= 10.0:
            e1.append(state[0] - reference.sample(t).position)
        state = advance(setup.plant, state, setup.actuator.output(u),
                        t if since < 0.0 else since, dt, setup.integration_step)
        if abs(state[0]) > 1e3:
            return np.inf
    return float(np.sqrt(np.mean(np.square(e1))))


def test_a_restarted_case1_valve_plant_stalled_2_s_is_tracked_again_only_from_a_rejoin():
    assert restarted_case1_valve(rejoin=1.0, stall=2.0) < 2e-3     # 7.3e-4 rad
    assert restarted_case1_valve(rejoin=0.0, stall=2.0) > 0.1      # 0.48 rad: still bringing
    #                                                                the stall's throw back
