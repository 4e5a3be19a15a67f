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

"""Whether the controller's loop is closed: when its law may adapt, when it starts again.

docs/actuator_sensor.md §10. An adaptive law learns from the error its command causes; while the
command reaches no plant (nobody subscribes ``voltage_command``, or a new plant does not hear it
yet) the error is the drift of a joint held at 0 V, and learning from it winds the weights up
(the issue measured a controller that then banged between its limits for good). So:

* the law adapts only while the command is heard: at least one subscription matched on
  ``voltage_command``, and, on a stream from a new writer of ``joint_states`` (a restarted plant),
  only once a subscription matched after the old stream's last state (the new plant's: a
  restarted plant was seen to hear the controller seconds after the controller got its states);
* a stream that comes back after a gap or from a restarted plant (its stamps jump back, or
  forward by more than ``restart_gap``, or it comes after the node's ``state_timeout`` ran out:
  a plant started again at once can send its first state within ``restart_gap`` of the old
  one's last, 0.79 s on a fast day) starts the adaptation again: from the last state that
  tracked (``restart_from: tracked``) or from the initial weights (``initial``), and the
  reference from the joint's state (``restart_rejoin``, reference.py's ``RejoinedReference``: a
  new plant starts where it starts, up to the reference's whole swing off it, and the law
  answered that at its command limit).

A new writer: a writer of ``joint_states`` is known that was not before (the node asks the ROS
graph, only at the first state and at a new stream; a killed plant's writer stays in the graph
for the DDS lease, about 20 s, beside its successor's). A stall of the same plant, no new writer
known, restarts without a hold.

"Tracked": the RMS of e1 over a block of ``TRACK_BLOCK`` s of served states, all adapting, below
``tracked_error``; the state at the end of the newest such block is kept. The watch only decides;
the node applies (ros/controller.py). No time-outs here: a stream without new states is the
node's ``state_timeout``, which the node says with the state that ends it (``after_timeout``).
In lockstep (simulated time) the plant steps only on a command, so each state shows the last
command was heard: there the watch only restarts, it never holds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import AbstractSet, Callable, Hashable, NamedTuple, Optional

from .parameter_fields import check_fields, parameter

TRACK_BLOCK = 1.0   # s of stamps per tracking block


class RestartFrom(str, Enum):
    """Where a new stream's adaptation starts."""

    TRACKED = 'tracked'     # the adaptive state at the end of the newest block that tracked
    INITIAL = 'initial'     # the initial weights, zeta 0, the inverse's initial estimate


@dataclass(frozen=True)
class ClosedLoopSettings:
    """When the adaptation is held and when it starts again (fixed once started)."""

    restart_gap: float = parameter(1.0, 'A joint_states stamped before the last one, or more '
                                   'than this after it, begins a new stream: the adaptation '
                                   'starts again (restart_from)', unit='s', low=1e-3, high=1e6)
    restart_from: str = parameter(RestartFrom.TRACKED.value, 'Where a new stream starts the '
                                  'adaptation: tracked (the adaptive state at the end of the '
                                  'last 1 s that tracked; the initial weights if none did) or '
                                  'initial', choices=tuple(x.value for x in RestartFrom))
    restart_rejoin: float = parameter(1.0, 'Time constant with which the reference, on a new '
                                      "stream, starts at the joint's state and returns to "
                                      'theta_d (critically damped); 0 means none (the reference '
                                      'as the clock has it)', unit='s', low=0.0, high=1e3)
    tracked_error: float = parameter(0.01, 'RMS of e1 over 1 s of adapting below which the '
                                     'adaptive state counts as tracking (restart_from tracked)',
                                     unit='rad', low=0.0, high=1e3)

    def __post_init__(self) -> None:
        check_fields(self)


class Verdict(NamedTuple):
    """What to do with one served state, before the law runs on it."""

    restart: bool      # a new stream: start the adaptation again first
    new_writer: bool   # the stream is a new writer's (a restarted plant)
    adapts: bool       # the law may adapt on this state


class ClosedLoopWatch:
    """Follows the stream of served states and the command's subscriptions; gives verdicts."""

    def __init__(self, settings: ClosedLoopSettings = ClosedLoopSettings(),
                 lockstep: bool = False) -> None:
        self.settings = settings
        self.lockstep = lockstep
        self._last_stamp: Optional[int] = None       # ns, of the last served state
        self._writers: AbstractSet[Hashable] = frozenset()   # every writer known so far
        self._subscribers = 0
        self._matches = 0             # how often the subscription count rose: a new match
        self._matches_at_last = 0     # _matches at the last served state
        self._awaiting_match: Optional[int] = None   # a new writer's stream: _matches to beat
        self._block_start: Optional[int] = None
        self._block_sum = 0.0
        self._block_count = 0
        self.restarts = 0

    def subscribers(self, count: int) -> None:
        """The subscriptions matched on the command now (ask often: a rise is a new match)."""
        if count > self._subscribers:
            self._matches += 1
        self._subscribers = count

    def state(self, stamp_ns: int, subscribers: int,
              writers: Callable[[], AbstractSet[Hashable]] = frozenset,
              after_timeout: bool = False) -> Verdict:
        """The verdict on a state stamped ``stamp_ns``, ``subscribers`` matched on the command.

        ``writers``: the writers of the state's topic known now, asked at the first state and at
        a new stream only. ``after_timeout``: the node's state time-out ran out since the last
        state (it stopped commanding): this state begins a new stream.
        """
        self.subscribers(subscribers)
        last, gap = self._last_stamp, int(self.settings.restart_gap * 1e9)
        restart = last is not None and (after_timeout or stamp_ns < last
                                        or stamp_ns - last > gap)
        new_writer = False
        if last is None or restart:
            known, self._writers = self._writers, self._writers | frozenset(writers())
            new_writer = restart and bool(self._writers - known)
        if restart:
            self.restarts += 1
            self._block_start = None
            self._awaiting_match = self._matches_at_last \
                if new_writer and not self.lockstep else None
        if self._awaiting_match is not None and self._matches > self._awaiting_match:
            self._awaiting_match = None
        self._last_stamp = stamp_ns
        self._matches_at_last = self._matches
        return Verdict(restart, new_writer, self.lockstep
                       or (subscribers > 0 and self._awaiting_match is None))

    def tracked(self, stamp_ns: int, e1: float, adapted: bool) -> bool:
        """Count the error of a served state; True at the end of a block that tracked."""
        if not adapted or not math.isfinite(e1):
            self._block_start = None
            return False
        if self._block_start is None:
            self._block_start, self._block_sum, self._block_count = stamp_ns, 0.0, 0
        self._block_sum += e1 * e1
        self._block_count += 1
        if stamp_ns - self._block_start < TRACK_BLOCK * 1e9:
            return False
        rms = math.sqrt(self._block_sum / self._block_count)
        self._block_start = None
        return rms < self.settings.tracked_error
