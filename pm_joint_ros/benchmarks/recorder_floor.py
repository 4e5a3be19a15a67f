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


"""The recorder's floor: a process with the recorder's subscriptions that only counts.

    python -m pm_joint_ros.benchmarks.recorder_floor OUT [--one-take]

It takes as the recorder takes (all that is queued, up to the recorder's batch) or, with
``--one-take``, one message per executor wake-up, as rclpy serves a subscription (and the
recorder did before it took all). The count and the first and last receive time (ns) go to
``OUT`` as JSON every flush period (as the recorder flushes) and at the end (SIGINT).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import List, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from ..ros.interface import keep_discovery_local
from ..ros.recorder import RECORD_DEPTH, RECORDED_TYPES, RecorderOptions, TAKE_AT_ONCE


def count(out: Path, take_all: bool = True) -> int:
    """Count what the recorder's subscriptions receive until SIGINT, saving to ``out``."""
    keep_discovery_local()
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)   # SIGINT: KeyboardInterrupt
    node = Node('bench_floor')
    seen = {'count': 0, 'first': 0, 'last': 0}

    def on_messages(subscription: Subscription, taken: int = 1,
                    most: int = TAKE_AT_ONCE if take_all else 1) -> None:
        """Count the message taken (1) and the ones queued behind it."""
        with subscription.handle:
            while taken < most and \
                    subscription.handle.take_message(subscription.msg_type, True) is not None:
                taken += 1
        if not taken:
            return
        now = time.time_ns()
        seen['count'] += taken
        seen['first'] = seen['first'] or now
        seen['last'] = now

    def save() -> None:
        if not out.exists() or json.loads(out.read_text()) != seen:
            out.write_text(json.dumps(seen))
    subscriptions: List[Subscription] = []
    for topic, msg_type in RECORDED_TYPES.items():
        subscriptions.append(node.create_subscription(
            msg_type, topic, lambda _, i=len(subscriptions): on_messages(subscriptions[i]),
            QoSProfile(depth=RECORD_DEPTH), raw=True))
    node.create_timer(RecorderOptions.flush_period, save)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for subscription in subscriptions:      # what is queued, as the recorder's drain
            on_messages(subscription, 0, RECORD_DEPTH)
        save()
        rclpy.try_shutdown()
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='python -m pm_joint_ros.benchmarks.recorder_floor',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('out', type=Path, help='the JSON file of the count')
    parser.add_argument('--one-take', action='store_true',
                        help='one message per executor wake-up instead of all that is queued')
    args = parser.parse_args(argv)
    return count(args.out, take_all=not args.one_take)


if __name__ == '__main__':
    sys.exit(main())
