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

"""Node processes die and come back in a wall-clock run: the others keep working.

These runs use the physical joint (config/physical.yaml): like a real antagonistic pair it rests
near theta = 0 on 0 V. The paper's normalized cases are open-loop unstable (g = d1 y1 + d2 y2 has
a pole at +0.78 1/s in Case 1), so on the plant's safe 0 V their joint drifts away exponentially
while no controller runs, and how far it gets depends on how long a new one takes to start.
A recorder runs beside them throughout; its bag must show the run through the fault, and hold
every state the watcher (a listener in another process) received while the recorder knew the
plant. The node processes run with Fast DDS's defaults (its 20 s lease): a node started again is
heard as soon as it is discovered (1.5-4.5 s from its start), the nodes' control inputs being
best effort on a wall clock, and nothing stalls when the dead one's lease runs out
(docs/design.md §8).
"""
import os
import signal
import subprocess
import itertools
import time
import warnings
from collections import defaultdict

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from mcap.exceptions import EndOfFile
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message
from rclpy.time import Time
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from pm_joint_ros.ros.monitor import SilMonitor
from pm_joint_ros.ros.processes import start_node
from pm_joint_ros.ros.spinning import shut_down, spin_until, wait_until

from ros_harness import counters_of, ros_context
from scenario_runs import CONFIG

SCENARIO = CONFIG / 'physical.yaml'
RATE = 500.0        # Hz: control and state publish rate, a lighter load than 1 kHz on 2 cores
DELIVERY = 30.0    # s: the longest the recorder is given to catch up with the watcher
TRACKING = 0.01     # rad: RMS of e1 over 1 s that counts as tracking (offline at 500 Hz: 6.6e-4)
LEASE = 20.0        # s: Fast DDS's default participant lease, after which a dead peer is dropped
STALL = 0.25        # s between two served states: a stall (0.3-1.2 s at the lease, when stalled)
PAUSE = 0.6         # s a plant is stopped (SIGSTOP) for


def start(module, domain_id, *params):
    return start_node(module, SCENARIO, params, domain_id, output=subprocess.DEVNULL, rate=RATE)


def stop(child) -> int:
    """SIGINT to the process group, as Ctrl-C; its exit status."""
    os.killpg(child.pid, signal.SIGINT)
    return child.wait(timeout=30)


def recorded(bag):
    """The messages of a closed bag per topic, with their receive times (ns, wall clock)."""
    types = {'/joint_states': JointState, '/voltage_command': Float64,
             '/diagnostics': DiagnosticArray, '/reference': JointState}
    messages = defaultdict(list)
    with Reader(bag) as reader:
        for connection, timestamp, data in reader.messages():
            if connection.topic in types:
                messages[connection.topic].append(
                    (timestamp, deserialize_message(bytes(data), types[connection.topic])))
    return messages


def stamps(messages):
    """Header stamps in ns: when the plant published, whenever the recorder got them."""
    return np.array([Time.from_msg(msg.header.stamp).nanoseconds for _, msg in messages])


def last_counters(messages, node):
    """The counters of ``node`` in the last of its diagnostics in the bag."""
    mine = [msg for _, msg in messages if msg.status[0].name.endswith(node)]
    return counters_of(mine[-1])


def received(messages):
    return np.array([timestamp for timestamp, _ in messages])


def between(times, start, end=None):
    """How many times lie in (start, end); no end: up to the bag's close."""
    return int(np.count_nonzero((times > start) & (times < (end or np.inf))))


def missing_states(watcher, bag, plants):
    """States the watcher received that the bag lacks: each stamp, and how it lies to the bag's.

    ``plants`` gives each plant's run as (start, end) wall times (ns); in each, a state counts
    from the first of that plant the recorder got (its discovery of the plant) on. A run with an
    end is a plant SIGKILLed then: its newest state the watcher got is not counted when it is the
    only one missing. The kill can fall inside that publish, and DDS sends a sample to each reader
    in turn, so one reader can have it and the other never (2 of 130 runs of bare rclpy readers:
    docs/benchmarks.md, "A message in flight when its writer is SIGKILLed").
    """
    kept = set(stamps(bag['/joint_states']).tolist())
    missing = []
    for start, end in plants:
        mine = [s for s in kept if start < s < end]
        if not mine:
            missing.append(f'none of the plant of ({start}, {end})')
            continue
        first, last = min(mine), max(mine)
        got = [s for s in sorted(watcher.samples.states) if first <= s < end]
        lacking = [s for s in got if s not in kept]
        if end < np.inf and lacking and lacking == got[-1:]:
            warnings.warn(f"the killed plant's last state {lacking[0]} is not in the bag "
                          f'(+{(lacking[0] - last) / 1e6:.1f} ms): in flight at the kill, not '
                          'counted')
            lacking = []
        missing += [f'{s} ({(s - last) / 1e6:+.1f} ms from the last state of its plant in the '
                    'bag)' for s in lacking]
    return missing


def kill(child):
    if child.poll() is None:
        os.killpg(child.pid, signal.SIGKILL)
    child.wait()


class Watcher(SilMonitor):
    """The run monitor, plus the latest diagnostics' counters of each node."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.counters = {}
        self.create_subscription(DiagnosticArray, 'diagnostics', self.on_diagnostics, 100)

    def on_diagnostics(self, msg):
        node = msg.status[0].name.split(': ')[-1]
        self.counters[node] = counters_of(msg)

    def counter(self, node, key):
        return self.counters.get(node, {}).get(key, 0)

    def states_after(self, t_ns, count):
        """Whether ``count`` states stamped after ``t_ns`` are in.

        Only the newest are looked at, since a plant's states come in stamp order (cheap, as
        this is checked after every callback).
        """
        newest = list(itertools.islice(reversed(self.samples.states), count))
        return len(newest) == count and min(newest) > t_ns

    def tracking(self, last=1.0):
        """Whether the RMS of e1 over the last ``last`` s of control instants is under TRACKING.

        Instants whose state this (busy) listener missed are left out; most must be there.
        Only the newest references are looked at, so that the check costs the same however long
        the run (it is asked through ``throttled``). What was judged is kept in
        ``self.judged`` for the failure message.
        """
        refs = self.samples.references[-int(2 * last * RATE):]
        if len(refs) < 10 or (refs[-1][0] - refs[0][0]) / 1e9 < last:
            self.judged = f'{len(refs)} control instants seen'
            return False
        newest = refs[-1][0]
        recent = [(stamp, theta_d) for stamp, theta_d, _ in refs if newest - stamp <= last * 1e9]
        e1 = np.array([self.samples.states[stamp][0] - theta_d for stamp, theta_d in recent
                       if stamp in self.samples.states])
        rms = float(np.sqrt(np.mean(e1 ** 2))) if e1.size else np.nan
        self.judged = (f'RMS e1 {rms:.3g} rad over {e1.size} of {len(recent)} instants, the '
                       f'newest {(time.time_ns() - newest) / 1e9:.1f} s old; counters '
                       f'{self.counters}')
        return e1.size > len(recent) / 2 and rms < TRACKING


def newest_flushed(bag, topic):
    """The newest ``topic`` message (serialized) a running recorder has flushed to its bag.

    Reads the MCAP file as far as it is written (the recorder flushes a whole chunk every 0.2 s);
    None before the first.
    """
    channels, newest = {}, None
    try:
        with open(bag / 'bag.mcap', 'rb') as file:
            for record in StreamReader(file).records:
                if isinstance(record, Channel):
                    channels[record.id] = record.topic
                elif isinstance(record, Message) and channels.get(record.channel_id) == topic:
                    newest = record.data
    except (OSError, EndOfFile):
        pass            # not there yet, or the chunk being written
    return newest


def throttled(check, period=0.1):
    """``check`` as a condition for spin_until, run at most every ``period`` s.

    spin_until asks after every callback, thousands of times a second; a check that costs
    more than a callback (the tracking judgement, reading the bag) would starve the watcher.
    """
    due = [0.0]

    def condition():
        if time.monotonic() < due[0]:
            return False
        due[0] = time.monotonic() + period
        return check()
    return condition


def flushed(bag, topic):
    """A condition for spin_until: the recorder has flushed a ``topic`` message."""
    return throttled(lambda: newest_flushed(bag, topic) is not None, 0.2)


def newest_state_flushed(bag):
    """The stamp (ns) of the newest joint_states flushed to the bag; None before the first."""
    data = newest_flushed(bag, '/joint_states')
    return None if data is None else \
        Time.from_msg(deserialize_message(data, JointState).header.stamp).nanoseconds


@pytest.fixture
def watched(domain_id, tmp_path):
    """The watcher, its executor, the children to kill, ``close_bag()`` and ``hears_both()``.

    ``close_bag()`` sends Ctrl-C to the recorder beside them, which must end cleanly, and returns
    its bag's messages. The watcher spins no more by then, so what it received is fixed; first
    the recorder is given up to DELIVERY s to have flushed the newest state the watcher got (the
    two listeners are not served at the same instant, and a recorder starved of CPU lags).

    ``hears_both()`` waits until the watcher has commands and the recorder has states and
    commands flushed: what the bag is checked for after a kill needs both listeners matched to
    both nodes before it, and under load one DDS endpoint pair was seen matched seconds after
    the others.
    """
    bag = tmp_path / 'bag'
    recorder = start('record', domain_id, f'output:={bag}')
    children = [recorder]

    def close_bag():
        newest = max(watcher.samples.states)
        wait_until(lambda: (newest_state_flushed(bag) or 0) >= newest, DELIVERY,
                   lambda: time.sleep(0.2))
        assert stop(recorder) == 0
        return recorded(bag)

    def hears_both():
        assert spin_until(executor, lambda: watcher.samples.commands)
        for topic in ('/joint_states', '/voltage_command'):
            assert spin_until(executor, flushed(bag, topic)), f'the recorder has no {topic}'
    try:
        with ros_context(domain_id) as context:
            watcher = Watcher(context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(watcher)
            try:
                yield watcher, executor, children, close_bag, hears_both
            finally:
                shut_down(executor, [watcher])
    finally:
        # only once this process's participant is gone: destroying it right after the peers'
        # SIGKILL crashed pytest twice in about 20 runs (a segfault in destroy_node; the race
        # with DDS reporting the dead peers is the likely cause, not a proven one)
        for child in children:
            kill(child)


def kill_and_see_it_timed_out(watcher, executor, child, node, counter):
    """Kill ``child``; wait until ``node`` counts one more ``counter``.

    Returns the count before and the wall time (ns) of the kill.
    """
    timeouts = watcher.counter(node, counter)
    killed = time.time_ns()
    kill(child)
    assert spin_until(executor, lambda: watcher.counter(node, counter) == timeouts + 1)
    return timeouts, killed


def judge_the_restarted_run(watcher, executor, within=120.0):
    """Once the restarted node commands, it must track on its own instants within ``within`` s.

    Then a few seconds more (1000 commands) for the recorder before its bag is closed.
    """
    commands = len(watcher.samples.commands)
    assert spin_until(executor, lambda: len(watcher.samples.commands) > commands + 100)
    for kept in (watcher.samples.references, watcher.samples.commands, watcher.samples.outputs):
        kept.clear()
    assert spin_until(executor, throttled(watcher.tracking), timeout=within), watcher.judged
    more = len(watcher.samples.commands) + 1000
    assert spin_until(executor, lambda: len(watcher.samples.commands) > more)


def test_killed_controller_is_timed_out_by_the_plant_and_a_new_one_tracks(watched, domain_id):
    watcher, executor, children, close_bag, hears_both = watched
    controller = start('controller', domain_id)        # first: no command timeout at start
    children.append(controller)
    assert spin_until(executor, lambda: 'controller' in watcher.counters)
    plant = start('plant', domain_id, 'command_timeout:=0.3')
    children.append(plant)
    assert spin_until(executor, throttled(watcher.tracking), timeout=120), watcher.judged
    hears_both()
    timeouts, killed = kill_and_see_it_timed_out(watcher, executor, controller, 'plant',
                                                 'command_timeouts')
    assert spin_until(executor, lambda: watcher.states_after(killed, 101))   # the plant goes on
    assert plant.poll() is None
    restarted = time.time_ns()
    children.append(start('controller', domain_id))
    judge_the_restarted_run(watcher, executor)
    bag = close_bag()
    assert between(received(bag['/voltage_command']), 0, restarted) > 100   # the first one's
    # the plant went on (> 100 states, the watcher saw) and the recorder with it: it lost none
    assert between(stamps(bag['/joint_states']), killed, restarted) > 100
    assert missing_states(watcher, bag, [(0, np.inf)]) == []
    assert between(received(bag['/voltage_command']), restarted) > 100      # the new one's
    # the recording shows the time-out (and any later one a stalled machine may add)
    assert last_counters(bag['/diagnostics'], 'plant')['command_timeouts'] >= timeouts + 1


def test_a_plant_paused_past_the_state_timeout_within_restart_gap_begins_a_new_stream(
        watched, domain_id):
    # SIGSTOP for PAUSE: past the controller's state_timeout (0.3 s), within its restart_gap
    # (1 s): the stamps alone would call the states after it the same stream
    watcher, executor, children, _, _ = watched
    plant = start('plant', domain_id)
    children += [plant, start('controller', domain_id, 'state_timeout:=0.3')]
    assert spin_until(executor, throttled(watcher.tracking), timeout=120), watcher.judged
    timeouts = watcher.counter('controller', 'state_timeouts')
    restarts = watcher.counter('controller', 'adaptation_restarts')
    os.killpg(plant.pid, signal.SIGSTOP)
    paused = time.monotonic()
    assert spin_until(executor, lambda: time.monotonic() > paused + PAUSE)
    os.killpg(plant.pid, signal.SIGCONT)
    assert spin_until(executor, lambda: watcher.counter('controller', 'adaptation_restarts')
                      == restarts + 1, timeout=10.0)
    assert watcher.counter('controller', 'state_timeouts') == timeouts + 1
    assert spin_until(executor, throttled(watcher.tracking), timeout=30.0), watcher.judged


def test_killed_plant_stops_the_controller_and_a_new_plant_is_tracked_without_a_reset(
        watched, domain_id):
    watcher, executor, children, close_bag, hears_both = watched
    plant = start('plant', domain_id)
    controller = start('controller', domain_id, 'state_timeout:=0.3')
    children += [plant, controller]
    assert spin_until(executor, throttled(watcher.tracking), timeout=120), watcher.judged
    hears_both()                    # the one 0 V command comes after the kill
    timeouts, killed = kill_and_see_it_timed_out(watcher, executor, plant, 'controller',
                                                 'state_timeouts')
    assert spin_until(executor, lambda: watcher.samples.commands[-1] == 0.0)
    assert controller.poll() is None
    restarted = time.time_ns()
    children.append(start('plant', domain_id))
    # no ~/reset: the controller starts its adaptation again on the new stream by itself (after
    # its state time-out, though the new plant's first state may come within restart_gap, 1 s,
    # of the old one's last: 0.79 s on a fast day)
    judge_the_restarted_run(watcher, executor, within=30.0)
    # and goes on past the dead plant's DDS lease (20 s), where reliable inputs stalled it
    lease_over = killed + int((LEASE + 5.0) * 1e9)
    assert spin_until(executor, lambda: time.time_ns() > lease_over, timeout=LEASE + 35.0)
    assert spin_until(executor, throttled(watcher.tracking), timeout=5.0), watcher.judged
    bag = close_bag()
    served = np.sort(stamps(bag['/reference']))             # one per state the law ran on
    served = served[(served > killed + (LEASE - 5.0) * 1e9) & (served < lease_over)]
    assert served.size > 1000 and np.diff(served).max() < STALL * 1e9
    assert between(stamps(bag['/joint_states']), 0, killed) > 100
    assert 0.0 in [msg.data for _, msg in bag['/voltage_command']]     # the one 0 V command
    assert between(stamps(bag['/joint_states']), restarted) > 100     # the new plant's
    assert missing_states(watcher, bag, [(0, killed), (restarted, np.inf)]) == []
    assert last_counters(bag['/diagnostics'], 'controller')['state_timeouts'] >= timeouts + 1
    assert last_counters(bag['/diagnostics'], 'controller')['adaptation_restarts'] >= 1
