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

"""Run in a test host of test_across_hosts.py: watch a lockstep run, save its trace.

    python netns_watcher.py INSTANTS OUT.npz

Listens with the entry script's monitor; prints "ready" once it sees the controller's
publishers (start the plant after that, so no command goes by unheard), then waits until
INSTANTS control instants are complete and writes their trace (RunSamples.trace) to OUT.npz.
"""
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor

from pm_joint_ros.ros.monitor import SilMonitor
from pm_joint_ros.ros.spinning import shut_down, spin_until

HANG_GUARD = 300.0   # s of wall time


def main(instants: int, out: str) -> int:
    rclpy.init()
    monitor = SilMonitor()
    executor = SingleThreadedExecutor()
    executor.add_node(monitor)
    deadline = time.monotonic() + HANG_GUARD
    try:
        spin_until(executor, monitor.controller_is_up, HANG_GUARD)
        print('ready', flush=True)
        if not spin_until(executor, lambda: monitor.samples.instants() >= instants,
                          deadline - time.monotonic()):
            print(f'netns_watcher: {monitor.samples.instants()} of {instants} instants '
                  f'in {HANG_GUARD:g} s', file=sys.stderr)
            return 1
        trace = monitor.samples.trace()
        np.savez(out, **{key: values[:instants] for key, values in trace.items()})
        return 0
    finally:
        shut_down(executor, [monitor], monitor.context)


if __name__ == '__main__':
    sys.exit(main(int(sys.argv[1]), sys.argv[2]))
