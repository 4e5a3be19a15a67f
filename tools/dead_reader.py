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

"""What a SIGKILLed reader does to its writer: bare rclpy, no node of the package.

    .venv/bin/python tools/dead_reader.py [--depth 10000] [--reader reliable|best_effort]
        [--lifespan S] [--domain 125]

docs/design.md §8. A writer of std_msgs/Float64 at 500 Hz (reliable, KEEP_LAST ``--depth``, as
the nodes' ``STREAM_QOS``), each its own process with a reader of depth 1 (``--reader``): the
reader runs 6 s, is SIGKILLed, a new one starts 1 s later and runs 25 s, past the dead one's DDS
lease (20 s). Printed: how long after its start the new reader got its first message, and every
``publish`` call of the writer that took over 20 ms (when the lease ran out, say).
"""
import argparse
import os
import signal
import subprocess
import sys
import time

RATE = 500.0        # Hz
SLOW_PUBLISH = 0.02  # s


def run_writer(depth: int, lifespan: float) -> None:
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    rclpy.init()
    node = rclpy.create_node('writer')
    qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    if lifespan > 0.0:
        qos.lifespan = Duration(seconds=lifespan)
    pub = node.create_publisher(Float64, 'dead_reader', qos)
    start = time.monotonic()

    def tick() -> None:
        before = time.monotonic()
        pub.publish(Float64(data=before))
        took = time.monotonic() - before
        if took > SLOW_PUBLISH:
            print(f'writer: publish took {took:.3f} s at {before - start:.1f} s', flush=True)
    node.create_timer(1.0 / RATE, tick)
    rclpy.spin(node)


def run_reader(reliability: str) -> None:
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    rclpy.init()
    node = rclpy.create_node('reader')
    start = time.monotonic()
    first = []

    def on_message(_msg: Float64) -> None:
        if not first:
            first.append(time.monotonic() - start)
            print(f'reader: first message {first[0]:.3f} s after its start', flush=True)
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy[reliability.upper()])
    node.create_subscription(Float64, 'dead_reader', on_message, qos)
    rclpy.spin(node)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--depth', type=int, default=10000, help="the writer's history depth")
    parser.add_argument('--reader', choices=('reliable', 'best_effort'), default='reliable')
    parser.add_argument('--lifespan', type=float, default=0.0,
                        help="the writer's lifespan QoS in s (0: none)")
    parser.add_argument('--domain', type=int, default=125)
    parser.add_argument('--role', choices=('writer', 'reader'), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.role == 'writer':
        run_writer(args.depth, args.lifespan)
        return 0
    if args.role == 'reader':
        run_reader(args.reader)
        return 0
    env = {**os.environ, 'ROS_DOMAIN_ID': str(args.domain)}

    def start(role: str) -> subprocess.Popen:
        return subprocess.Popen([sys.executable, __file__, '--role', role, '--depth',
                                 str(args.depth), '--reader', args.reader, '--lifespan',
                                 str(args.lifespan)], env=env, stderr=subprocess.DEVNULL)
    print(f'writer depth {args.depth}, lifespan {args.lifespan:g} s; {args.reader} readers',
          flush=True)
    writer = start('writer')
    time.sleep(2.0)
    for wait, kill in ((6.0, True), (25.0, False)):
        reader = start('reader')
        time.sleep(wait)
        reader.send_signal(signal.SIGKILL if kill else signal.SIGINT)
        reader.wait()
        if kill:
            print('reader SIGKILLed; a new one in 1 s', flush=True)
            time.sleep(1.0)
    writer.send_signal(signal.SIGINT)
    writer.wait()
    return 0


if __name__ == '__main__':
    sys.exit(main())
