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


"""The recorder section: the recorder process against its floor, messages kept of those offered.

The recorder (``record``, its default topics) against the floor (``recorder_floor``: the same
subscriptions, taking as the recorder takes, only counting) and the floor taking one message per
executor wake-up: a queue of ``BURST`` per topic offered at once (how fast each works through
it), and 1 kHz per topic, what a 1 kHz run offers, alone and beside two busy processes.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List

import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.node import Node

from ..ros.interface import joint_state, keep_discovery_local, STREAM_QOS
from ..ros.processes import stop_children
from ..ros.recorder import RECORDED_TYPES
from .harness import bench_domain, BenchRun, spread, STARTUP

RATE = 1000.0     # Hz per topic: what a 1 kHz run offers on each topic
# messages per topic, as fast as this process publishes: a queue the recorder works through
# (within its depth: none dropped), long enough that one lost time slice does not make the rate
BURST = 5000
BUSY = 'while True: pass'   # a busy process beside the recorder (the load of a simulation)
ONE_TAKE = 'floor, one take per wake-up'
CASES = ((f'queue of {BURST} per topic', BURST, 0.0, 0),
         ('1 kHz per topic', None, RATE, 0),
         ('1 kHz per topic, two busy processes beside', None, RATE, 2))


def _recorded_messages() -> Dict[str, object]:
    """One message of each type the recorder records by default, by topic."""
    samples = {name: msg_type() for name, msg_type in RECORDED_TYPES.items()}
    for name in ('joint_states', 'reference'):
        samples[name] = joint_state(samples[name].header.stamp, 0.1, 0.2, 0.3)
    return samples


class _Offer:
    """Publishers of the recorder's topics in this process, the bench's own context."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=bench_domain())
        self.node = Node('bench_offer', context=self.context)
        self.messages = _recorded_messages()
        self.publishers = [(self.node.create_publisher(type(msg), topic, STREAM_QOS), msg)
                           for topic, msg in self.messages.items()]

    def matched(self) -> bool:
        return all(pub.get_subscription_count() > 0 for pub, _ in self.publishers)

    def publish(self, per_topic: int, rate: float = 0.0) -> float:
        """``per_topic`` messages on every topic, at ``rate`` Hz per topic (0: at once).

        Returns the wall time (s) it took.
        """
        start = time.perf_counter()
        for k in range(per_topic):
            if rate > 0.0:
                delay = start + k / rate - time.perf_counter()
                if delay > 0.0:
                    time.sleep(delay)
            for pub, msg in self.publishers:
                pub.publish(msg)
        return time.perf_counter() - start

    def close(self) -> None:
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _settled(path: Path, quiet: float, timeout: float) -> None:
    """Wait until ``path`` has not changed for ``quiet`` s (the listener is through its queue)."""
    deadline, last, since = time.monotonic() + timeout, None, time.monotonic()
    while time.monotonic() < deadline:
        stat = path.stat() if path.exists() else None
        mark = (stat.st_size, stat.st_mtime_ns) if stat else None
        if mark != last:
            last, since = mark, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return
        time.sleep(0.05)


def recorder_run(kind: str, per_topic: int, rate: float, busy: int,
                 folder: Path) -> Dict[str, float]:
    """Offer ``per_topic`` messages on each of the recorder's topics to a listener process.

    ``kind`` 'recorder' is ``python -m pm_joint_ros.record``; 'floor' is ``recorder_floor``,
    ``ONE_TAKE`` the same taking one message per wake-up.
    ``busy`` busy processes run beside it. Returns how many were offered and kept, the rate
    offered and the rate the listener took them in (messages over its first to last receive).
    """
    from rosbags.rosbag2 import Reader
    out = folder / f'{kind}-{time.time_ns()}'
    env = {**os.environ, 'ROS_DOMAIN_ID': str(bench_domain())}
    if kind == 'recorder':
        args = [sys.executable, '-m', 'pm_joint_ros.record', '--ros-args', '-p',
                f'output:={out}']
        watched = out / f'{out.name}.mcap'
    else:
        args = [sys.executable, '-m', 'pm_joint_ros.benchmarks.recorder_floor', str(out),
                *(['--one-take'] if kind == ONE_TAKE else [])]
        watched = out
    load = [subprocess.Popen([sys.executable, '-c', BUSY]) for _ in range(busy)]
    listener = subprocess.Popen(args, env=env, start_new_session=True,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    offer = _Offer()
    try:
        deadline = time.monotonic() + STARTUP
        while not offer.matched():
            if time.monotonic() > deadline or listener.poll() is not None:
                raise RuntimeError(f'the {kind} process did not subscribe')
            time.sleep(0.05)
        time.sleep(0.5)       # the listener's side of the match
        took = offer.publish(per_topic, rate)
        for pub, _ in offer.publishers:     # in the listener's queue: it can have them all
            pub.wait_for_all_acked(Duration(seconds=STARTUP))
        _settled(watched, quiet=1.0, timeout=STARTUP + 10 * took)
    finally:
        stop_children([listener])
        offer.close()
        for process in load:
            process.kill()
            process.wait()
    if kind == 'recorder':
        with Reader(out) as reader:
            times = sorted(t for _, t, _ in reader.messages())
        kept, first, last = len(times), times[0], times[-1]
    else:
        seen = json.loads(out.read_text())
        kept, first, last = seen['count'], seen['first'], seen['last']
    offered = per_topic * len(offer.publishers)
    return {'offered': offered, 'kept': kept, 'offered_per_s': offered / took,
            'taken_per_s': (kept - 1) / ((last - first) / 1e9) if last > first else 0.0}


def recorder_rows(repeats: int, seconds: float) -> List[Dict[str, object]]:
    """The recorder against the floor, each case interleaved, repeat by repeat."""
    rows = []
    with tempfile.TemporaryDirectory(prefix='bench-recorder-') as folder:
        for label, per_topic, rate, busy in CASES:
            runs: Dict[str, List[Dict[str, float]]] = {'floor': [], ONE_TAKE: [],
                                                       'recorder': []}
            for _ in range(repeats):
                for kind in runs:
                    runs[kind].append(recorder_run(kind, per_topic or int(rate * seconds),
                                                   rate, busy, Path(folder)))
            for kind, results in runs.items():
                rows.append({'case': label, 'listener': kind,
                             'offered_per_s': spread([r['offered_per_s'] for r in results]),
                             'taken_per_s': spread([r['taken_per_s'] for r in results]),
                             'offered': results[0]['offered'],
                             'kept_min': min(r['kept'] for r in results),
                             'lossless_runs': sum(r['kept'] == r['offered'] for r in results)})
    return rows


def measure(run: BenchRun) -> List[Dict[str, object]]:
    keep_discovery_local()
    return recorder_rows(run.slow_repeats, run.seconds / 2)


def table(rows: List[Dict[str, object]]) -> List[str]:
    return ['| recorder, seven topics | listener | offered msg/s | taken msg/s, median '
            '(min-max) | kept, fewest | lossless runs |', '|---|---|---|---|---|---|',
            *(f"| {r['case']} | {r['listener']} | {r['offered_per_s']['median']:.0f} | "
              f"{_whole(r['taken_per_s'])} | {r['kept_min']} of {r['offered']} | "
              f"{r['lossless_runs']} of {r['taken_per_s']['repeats']} |" for r in rows), '']


def _whole(s: Dict[str, float]) -> str:
    """A spread of large numbers (messages per second) as 'median (min-max)', whole."""
    return f"{s['median']:.0f} ({s['min']:.0f}-{s['max']:.0f})"
