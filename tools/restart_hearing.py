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

"""How long a plant started again after a SIGKILL goes unheard by the running controller.

    .venv/bin/python tools/restart_hearing.py [--restarts 25] [--domain 120] [--profile XML]

docs/design.md §8. A controller (``state_timeout`` 0.3 s) runs throughout; N times a plant of
``config/physical.yaml`` (500 Hz, wall clock) is started, and this listener times how long from
its start until the plant's diagnostics say OK (it has heard a command; a plant without
commands times out and says WARN), then the plant runs 2 s more and is SIGKILLed, and the next
starts 1 s later. ``--profile``: a Fast DDS profile for the node processes (e.g.
``config/fastdds.xml``); without it Fast DDS's defaults. A line per restart, then the spread.
"""
import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor

from pm_joint_ros.ros.processes import start_node
from pm_joint_ros.ros.spinning import spin_until

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / 'config' / 'physical.yaml'
RATE = 500.0        # Hz: control and state publish rate, as the SIL tests
HEARD_WITHIN = 60.0  # s: a plant not heard by then counts as never


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--restarts', type=int, default=25)
    parser.add_argument('--domain', type=int, default=120, help='the ROS domain of the run')
    parser.add_argument('--profile', type=Path, default=None,
                        help='Fast DDS profile (FASTRTPS_DEFAULT_PROFILES_FILE) of the nodes')
    options = parser.parse_args()
    env = {} if options.profile is None else \
        {'FASTRTPS_DEFAULT_PROFILES_FILE': str(options.profile.resolve())}

    def start(module: str, *params: str) -> subprocess.Popen:
        return start_node(module, SCENARIO, params, options.domain, env, subprocess.DEVNULL,
                          rate=RATE)

    os.environ['ROS_DOMAIN_ID'] = str(options.domain)
    rclpy.init()
    node = rclpy.create_node('restart_hearing')
    levels = {}
    node.create_subscription(
        DiagnosticArray, 'diagnostics',
        lambda msg: levels.update({msg.status[0].name.split(': ')[-1]: msg.status[0].level}),
        100)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    controller = start('controller', 'state_timeout:=0.3')
    waits = []
    try:
        for i in range(options.restarts):
            levels.pop('plant', None)
            started = time.monotonic()
            plant = start('plant')
            heard = spin_until(executor, lambda: levels.get('plant') == DiagnosticStatus.OK,
                               timeout=HEARD_WITHIN)
            waits.append(time.monotonic() - started if heard else float('inf'))
            print(f'restart {i}: heard {waits[-1]:.1f} s after its start', flush=True)
            spin_until(executor, lambda: False, timeout=2.0)
            os.killpg(plant.pid, signal.SIGKILL)
            plant.wait()
            spin_until(executor, lambda: False, timeout=1.0)
    finally:
        os.killpg(controller.pid, signal.SIGINT)
        controller.wait()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    late = [w for w in waits if w > 15.0]
    print(f'{len(waits)} restarts, heard after {min(waits):.1f} to {max(waits):.1f} s; '
          f'{len(late)} after more than 15 s; load average {os.getloadavg()[0]:.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
