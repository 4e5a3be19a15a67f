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

"""Can a SIGKILLed writer's last sample reach one reader and not the other? Bare rclpy only.

    .venv/bin/python tools/kill_fanout.py [--trials 30] [--domain 210] [--busy] [--one-process]

Per trial: two readers (reliable, keep-last 1000; two processes, or two nodes of one process)
start, then a writer publishes sensor_msgs/JointState at 500 Hz (reliable, keep-last 100) with a
counter in the stamp, writing each counter to its log just before and just after publish();
after 1-4 s (seeded) it is SIGKILLed, and 3 s later the readers write what they got. A line per
trial, then the trials whose readers differ. ``--busy``: two busy processes beside. UDP only:
set FASTDDS_BUILTIN_TRANSPORTS=UDPv4. Results of 2026-12-14: docs/benchmarks.md.
"""
import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

QOS_DEPTH = {'writer': 100, 'reader': 1000}


def qos(depth: int):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def writer(log: Path) -> None:
    """Publish at 500 Hz once both readers are matched; log 'P n' before, 'D n' after."""
    import rclpy
    from sensor_msgs.msg import JointState
    rclpy.init()
    node = rclpy.create_node('fanout_writer')
    pub = node.create_publisher(JointState, 'joint_states', qos(QOS_DEPTH['writer']))
    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)   # unbuffered: kill-proof
    while pub.get_subscription_count() < 2:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)
    msg, count = JointState(), [0]
    msg.name = ['pm_joint']

    def tick() -> None:
        count[0] += 1
        msg.header.stamp.nanosec = count[0]
        msg.position = [float(count[0])]
        os.write(fd, b'P %d\n' % count[0])
        pub.publish(msg)
        os.write(fd, b'D %d\n' % count[0])
    node.create_timer(0.002, tick)
    rclpy.spin(node)


def reader(out: Path, nodes: int) -> None:
    """Subscribe with ``nodes`` nodes; on SIGTERM write the counters each got (OUT.0, OUT.1)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import JointState
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    executor, got = SingleThreadedExecutor(), [[] for _ in range(nodes)]
    for i in range(nodes):
        node = rclpy.create_node(f'fanout_reader_{os.getpid()}_{i}')
        node.create_subscription(JointState, 'joint_states',
                                 lambda m, kept=got[i]: kept.append(m.header.stamp.nanosec),
                                 qos(QOS_DEPTH['reader']))
        executor.add_node(node)
    Path(f'{out}.ready').touch()
    while not stop:
        executor.spin_once(timeout_sec=0.1)
    for i, kept in enumerate(got):
        Path(f'{out}.{i}').write_text(' '.join(map(str, kept)))


def trial(folder: Path, seconds: float, one_process: bool, env: dict) -> str:
    """One trial; its line: what each reader got and how the writer's last publish ended."""
    me = [sys.executable, __file__]
    if one_process:
        readers = [subprocess.Popen(me + ['reader', str(folder / 'r'), '2'], env=env)]
        outs, ready = [folder / 'r.0', folder / 'r.1'], [folder / 'r.ready']
    else:
        readers = [subprocess.Popen(me + ['reader', str(folder / n), '1'], env=env) for n in 'ab']
        outs, ready = [folder / 'a.0', folder / 'b.0'], [folder / 'a.ready', folder / 'b.ready']
    deadline = time.monotonic() + 30.0
    while not all(p.exists() for p in ready) and time.monotonic() < deadline:
        time.sleep(0.05)
    log = folder / 'writer.log'
    child = subprocess.Popen(me + ['writer', str(log)], env=env)
    while not (log.exists() and 'D ' in log.read_text()) and time.monotonic() < deadline + 30.0:
        time.sleep(0.02)
    time.sleep(seconds)
    child.send_signal(signal.SIGKILL)
    child.wait()
    time.sleep(3.0)
    for p in readers:
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=30)
    lines = log.read_text().split()
    entered, returned = int(lines[-1]), max(int(n) for k, n in zip(lines[::2], lines[1::2])
                                            if k == 'D')
    sets = [set(map(int, p.read_text().split())) for p in outs]
    differ = sorted(sets[0] ^ sets[1])
    return (f'{entered} published ({"killed inside the last" if entered > returned else "all"}'
            f' publish returned); readers got {len(sets[0])} and {len(sets[1])}; only one '
            f'reader had: {differ or "none"}; lost by a reader although published: '
            f'{sorted(set(range(1, returned + 1)) - (sets[0] & sets[1])) or "none"}')


def main() -> int:
    if sys.argv[1:2] == ['writer']:
        writer(Path(sys.argv[2]))
        return 0
    if sys.argv[1:2] == ['reader']:
        reader(Path(sys.argv[2]), int(sys.argv[3]))
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=30)
    parser.add_argument('--domain', type=int, default=210)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--busy', action='store_true', help='two busy processes beside')
    parser.add_argument('--one-process', action='store_true', help='both readers in one')
    args = parser.parse_args()
    env = dict(os.environ, ROS_DOMAIN_ID=str(args.domain))
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    busy = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(2 if args.busy else 0)]
    seconds, differing = random.Random(args.seed), 0
    try:
        for k in range(args.trials):
            with tempfile.TemporaryDirectory() as folder:
                line = trial(Path(folder), seconds.uniform(1.0, 4.0), args.one_process, env)
            differing += 'only one reader had: none' not in line
            print(f'trial {k + 1}: {line}', flush=True)
    finally:
        for p in busy:
            p.kill()
    print(f'{differing} of {args.trials} trials: the readers differ')
    return 0


if __name__ == '__main__':
    sys.exit(main())
