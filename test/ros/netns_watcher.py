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

HANG_GUARD = 300.0   # s of wall time


def main(instants: int, out: str) -> int:
    rclpy.init()
    monitor = SilMonitor()
    executor = SingleThreadedExecutor()
    executor.add_node(monitor)
    deadline = time.monotonic() + HANG_GUARD
    try:
        while not monitor.controller_is_up() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        print('ready', flush=True)
        while monitor.samples.instants() < instants:
            if time.monotonic() > deadline:
                print(f'netns_watcher: {monitor.samples.instants()} of {instants} instants '
                      f'in {HANG_GUARD:g} s', file=sys.stderr)
                return 1
            executor.spin_once(timeout_sec=0.1)
        trace = monitor.samples.trace()
        np.savez(out, **{key: values[:instants] for key, values in trace.items()})
        return 0
    finally:
        executor.shutdown()
        monitor.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main(int(sys.argv[1]), sys.argv[2]))
