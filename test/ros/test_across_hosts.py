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

"""Plant and controller on two hosts: two network namespaces joined by a veth pair.

Each test host holds one link-local address (169.254.X.1 and .2) and nothing else but its own
loopback, so DDS traffic can only go over the veth. Shared memory is switched off
(FASTDDS_BUILTIN_TRANSPORTS=UDPv4): /dev/shm is common to both namespaces and would otherwise
carry the messages past the network. Discovery stays at its default (LOCALHOST) and each host
names the other in ROS_STATIC_PEERS, as on two real machines. Needs root and iproute2 (CI has
both).
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from scenario_runs import CONFIG, scenario
from test_sil import offline

HERE = Path(__file__).resolve().parent
CASE1 = CONFIG / 'case1_deadzone.yaml'
INSTANTS = 2000                 # 2 s of lockstep at 1 kHz
WAIT = 300.0                    # s: hang guard, not a timing

pytestmark = pytest.mark.skipif(os.geteuid() != 0 or shutil.which('ip') is None,
                                reason='needs root and iproute2 to make the test hosts')


def ip(*args: str) -> None:
    subprocess.run(['ip', *args], check=True, capture_output=True)


@pytest.fixture
def hosts():
    """Two namespaces, a veth between them, 169.254.X.1 and .2; removed afterwards."""
    tag = os.getpid() % 250 + 1
    names = (f'pm_host_a{tag}', f'pm_host_b{tag}')
    links = (f'pm_a{tag}', f'pm_b{tag}')
    addresses = (f'169.254.{tag}.1', f'169.254.{tag}.2')
    for name in names:
        ip('netns', 'add', name)
    try:
        ip('link', 'add', links[0], 'type', 'veth', 'peer', 'name', links[1])
        for name, link, address in zip(names, links, addresses):
            ip('link', 'set', link, 'netns', name)
            ip('-n', name, 'addr', 'add', f'{address}/24', 'dev', link)
            ip('-n', name, 'link', 'set', link, 'up')
            ip('-n', name, 'link', 'set', 'lo', 'up')
        yield list(zip(names, links, addresses))
    finally:
        for name in names:
            subprocess.run(['ip', 'netns', 'del', name], capture_output=True)


def on_host(host, peer, domain_id, *command):
    """Start ``command`` inside test host ``host``, DDS over UDP to ``peer`` only."""
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain_id), 'ROS_STATIC_PEERS': peer[2],
           'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
    return subprocess.Popen(['ip', 'netns', 'exec', host[0], *command], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def tx_bytes(host) -> int:
    out = subprocess.run(['ip', 'netns', 'exec', host[0], 'cat',
                          f'/sys/class/net/{host[1]}/statistics/tx_bytes'],
                         check=True, capture_output=True, text=True).stdout
    return int(out)


def test_plant_and_controller_on_two_hosts_track_exactly_as_on_one(hosts, domain_id, tmp_path):
    a, b = hosts
    node = [sys.executable, '-m']
    params = ['--ros-args', '--params-file', str(CASE1)]
    sent_before = tx_bytes(a) + tx_bytes(b)
    trace_file = tmp_path / 'trace.npz'
    watcher = on_host(b, a, domain_id, sys.executable, str(HERE / 'netns_watcher.py'),
                      str(INSTANTS), str(trace_file))
    controller = on_host(b, a, domain_id, *node, 'pm_joint_ros.controller', *params,
                         '-p', 'use_sim_time:=true')
    plant = None
    try:
        assert watcher.stdout.readline().strip() == 'ready'   # it hears the controller
        plant = on_host(a, b, domain_id, *node, 'pm_joint_ros.plant', *params,
                        '-p', 'time_mode:=sim', '-p', 'start_subscribers:=2')
        out, _ = watcher.communicate(timeout=WAIT)
        assert watcher.returncode == 0, out
    finally:
        for child in (child for child in (plant, controller, watcher) if child is not None):
            if child.poll() is None:
                child.kill()
            child.communicate()
    live = np.load(trace_file)
    reference = offline('case1_deadzone', INSTANTS / scenario('case1_deadzone').control_rate)
    assert live['t'].size == INSTANTS
    assert np.max(np.abs(live['y1'] - reference['y1'])) <= 1e-9
    assert np.max(np.abs(live['u'] - reference['u'])) <= 1e-9
    # every control instant crossed the veth: a state one way, a command the other (> 100 B)
    assert tx_bytes(a) + tx_bytes(b) - sent_before > INSTANTS * 2 * 100
