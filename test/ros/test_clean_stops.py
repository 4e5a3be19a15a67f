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

"""SIGINT or SIGTERM at a random moment ends every command cleanly: its status, no traceback.

50 interrupts at seeded random delays from the moment the command has taken SIGINT and SIGTERM
over (its first step; its imports, about a second, come after it), several at a time: busy nodes
(a plant and a controller at 1 kHz in wall time, beside a running pair), the recorder recording
them, ``sil`` and ``sil --processes`` recording a lockstep run. A node and the recorder end with
0, ``sil`` with 130 (README); a bag, if the recorder had started one, is closed: metadata.yaml is
there, rosbags opens it, and the metadata counts every message the bag's file holds. Before that
moment a signal meets the interpreter's own start (site and the ROS wheels' ``.pth`` hook: 15 ms
on a quiet machine, once over 0.6 s on a loaded CI machine), where only Python's default handler
can answer.
"""
import os
import random
import signal
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from pm_joint_ros.ros.processes import start_node, stop_children
from ros_harness import new_domain_id
from scenario_runs import CONFIG

SEED = 13
INTERRUPTS = 50
AT_ONCE = 4               # interrupted processes running side by side
DELAY_FROM = 0.0          # s after the signals are taken over: the earliest interrupt
NODE_DELAY = 2.5          # s: the latest interrupt of a node or the recorder
SIL_DELAY = 6.0           # s: the latest interrupt of sil (it imports more, and starts nodes)
SCENARIO = CONFIG / 'physical.yaml'
RATE = ['-p', 'control_rate:=1000.0', '-p', 'publish_rate:=1000.0']
# What is interrupted, how many times of the 50, and the status it must end with.
TARGETS = (('plant', 12, 0), ('controller', 12, 0), ('record', 12, 0), ('sil', 7, 130),
           ('sil --processes', 7, 130))


def command(target, domain_id, folder):
    """The command line of ``target``; a node beside the busy pair, in a namespace of its own."""
    if target.startswith('sil'):
        return [sys.executable, '-m', 'pm_joint_ros.sil', str(SCENARIO), '--duration', '60',
                '--record', '--out', str(folder), *target.split()[1:]]
    args = [sys.executable, '-m', f'pm_joint_ros.{target}', '--ros-args', '--params-file',
            str(SCENARIO), *RATE, '-r', '__ns:=/extra']
    if target == 'controller':
        args += ['-r', 'joint_states:=/joint_states']      # the busy pair's states
    if target == 'record':
        args += ['-p', f'output:={folder / "bag"}', '-p',
                 'topics:=[/joint_states, /voltage_command, /reference, /controller_state]']
    return args


def takes_signals(child, timeout=60.0):
    """Wait until ``child`` catches SIGTERM (Python alone never does): it has run stop_early."""
    bit = 1 << (signal.SIGTERM - 1)
    deadline = time.monotonic() + timeout
    while child.poll() is None and time.monotonic() < deadline:
        status = Path(f'/proc/{child.pid}/status').read_text()
        caught = next(line for line in status.splitlines() if line.startswith('SigCgt:'))
        if int(caught.split()[1], 16) & bit:
            return
        time.sleep(0.002)


def interrupt(target, signum, delay, domain_id, folder):
    """Start ``target``, send ``signum`` ``delay`` s after it took the signals; status, stderr."""
    domain = domain_id if not target.startswith('sil') else new_domain_id()
    child = subprocess.Popen(command(target, domain_id, folder), start_new_session=True,
                             env={**os.environ, 'ROS_DOMAIN_ID': str(domain)},
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    takes_signals(child)
    try:
        child.communicate(timeout=delay)
    except subprocess.TimeoutExpired:
        child.send_signal(signum)
    try:
        _, stderr = child.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        child.kill()
        _, stderr = child.communicate()
    return child.returncode, stderr


def bag_is_closed(bag):
    """No bag (interrupted before the recorder began one), or a closed one.

    Closed: rosbags opens it, and its metadata.yaml, written as the bag is closed, counts exactly
    the messages its file holds, topic by topic.
    """
    if not bag.exists():
        return True
    if not (bag / 'metadata.yaml').exists():
        return False
    with Reader(bag) as reader:
        held = Counter(connection.topic for connection, _, _ in reader.messages())
        counted: Counter = Counter()
        for connection in reader.connections:
            counted[connection.topic] += connection.msgcount
        return counted == held and reader.message_count == sum(held.values())


@pytest.fixture
def busy_pair(domain_id):
    """A plant and a controller at 1 kHz in wall time, running throughout."""
    pair = [subprocess.Popen([sys.executable, '-m', f'pm_joint_ros.{name}', '--ros-args',
                              '--params-file', str(SCENARIO), *RATE], start_new_session=True,
                             env={**os.environ, 'ROS_DOMAIN_ID': str(domain_id)},
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for name in ('plant', 'controller')]
    yield
    for child in pair:
        os.killpg(child.pid, signal.SIGINT)
    assert [child.wait(timeout=30) for child in pair] == [0, 0]


def test_50_interrupts_at_random_moments_end_cleanly_with_closed_bags(busy_pair, domain_id,
                                                                      tmp_path):
    rng = random.Random(SEED)
    runs = [(target, status, rng.choice((signal.SIGINT, signal.SIGTERM)),
             rng.uniform(DELAY_FROM, SIL_DELAY if target.startswith('sil') else NODE_DELAY))
            for target, count, status in TARGETS for _ in range(count)]
    rng.shuffle(runs)
    assert len(runs) == INTERRUPTS

    def run(index):
        target, status, signum, delay = runs[index]
        folder = tmp_path / str(index)
        code, stderr = interrupt(target, signum, delay, domain_id, folder)
        closed = bag_is_closed(folder / 'bag')
        ok = code == status and 'Traceback' not in stderr and closed
        return ok, f'{target} {signum.name} after {delay:.2f} s: status {code}, ' \
            f'bag closed {closed}, stderr {stderr[-600:]!r}'
    with ThreadPoolExecutor(AT_ONCE) as pool:
        results = list(pool.map(run, range(INTERRUPTS)))
    failed = [what for ok, what in results if not ok]
    assert failed == [], '\n'.join(failed)


EARLY_STOPS = [i * 0.02 for i in range(16)]     # s after the start: 0 to 0.3 s, its imports


@pytest.mark.parametrize('delay', EARLY_STOPS)
def test_a_child_node_stopped_during_its_first_imports_ends_without_a_traceback(
        delay, domain_id, capfd):
    child = start_node('plant', SCENARIO, [], domain_id)
    time.sleep(delay)
    stop_children([child])
    assert child.returncode in (0, -signal.SIGTERM)     # stopped, not killed after 10 s
    assert 'Traceback' not in capfd.readouterr().err


CONSOLE_STOPS = [0.0, 0.1, 0.2, 0.4, 0.7, 1.0]    # s after it took the signals: imports, spin


def interrupt_console_script(args, delay, domain_id):
    """Start a console script as ``ros2 run`` does; SIGINT ``delay`` s after it took signals."""
    child = subprocess.Popen([str(Path(sys.executable).parent / args[0]), *args[1:]],
                             start_new_session=True,
                             env={**os.environ, 'ROS_DOMAIN_ID': str(domain_id)},
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    takes_signals(child)
    time.sleep(delay)
    child.send_signal(signal.SIGINT)
    _, stderr = child.communicate(timeout=60)
    return child.returncode, stderr


@pytest.mark.parametrize('delay', CONSOLE_STOPS)
def test_the_console_script_of_a_node_ros2_runs_ends_cleanly_on_an_early_sigint(
        delay, domain_id):
    """``ros2 run pm_joint_ros plant`` runs this script: a Ctrl-C in its first second is a stop."""
    code, stderr = interrupt_console_script(['plant', '--ros-args', '--params-file',
                                             str(SCENARIO)], delay, domain_id)
    assert code == 0 and 'Traceback' not in stderr, stderr


@pytest.mark.parametrize('command', ['plant', 'controller', 'record', 'sil'])
def test_a_command_module_loads_no_rclpy_before_its_main_takes_the_signals(command):
    """A console script imports the command's module, then calls main: the import is light."""
    code = (f'import sys, pm_joint_ros.{command}; '
            'print(sorted(m for m in sys.modules if m.startswith(("rclpy", "numpy"))))')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == '[]'


@pytest.mark.parametrize('module', ['sil', 'ros.sil_run', 'ros.plant', 'ros.controller',
                                    'ros.recorder', 'ros.bag'])
def test_a_run_and_its_nodes_import_no_scipy(module):
    """SciPy is the fit's (identify), not a run's.

    Its imports took 7 to 15 s on a busy machine: a ``sil`` signalled at its start imported
    them before it could end (a bag of 0 messages, then 9 to 20 s to status 130).
    """
    code = f'import sys, pm_joint_ros.{module}; print("scipy" in sys.modules)'
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == 'False'


@pytest.mark.parametrize('delay', [0.0, 0.3, 0.8])
def test_the_sil_console_script_ends_with_130_on_a_sigint_during_its_imports(
        delay, domain_id, tmp_path):
    """Its imports (about a second) follow its taking the signals: a Ctrl-C then is a stop."""
    code, stderr = interrupt_console_script(['sil', str(SCENARIO), '--out', str(tmp_path)],
                                            delay, domain_id)
    assert code == 130 and 'Traceback' not in stderr, stderr
