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

"""Nodes for a whole run: the executors, the parameters a run sets, the nodes as processes.

What the entry script and the benchmarks share: which executors may spin the nodes, the
parameters a run sets on top of a scenario file, and how a node is started as its own process
(as a launch file would), checked and stopped again. How a signal stops this process's own run
between two spins is core/stop_request.py's.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import IO, Mapping, Optional, Sequence, Union

from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter


def node_overrides(time_mode: str, real_time_factor: float, subscribers: int):
    """Parameters the entry script sets on top of the scenario file, per node."""
    sim = time_mode == 'sim'
    return {'plant': [Parameter('time_mode', value=time_mode),
                      Parameter('real_time_factor', value=float(real_time_factor)),
                      Parameter('start_subscribers', value=subscribers)],
            'controller': [Parameter('use_sim_time', value=sim)]}


EXECUTORS = {'single': SingleThreadedExecutor, 'events': EventsExecutor}


def start_node(name: str, scenario_file: Path, overrides: Sequence[Union[Parameter, str]] = (),
               domain_id: Optional[int] = None, env: Optional[Mapping[str, str]] = None,
               output: Optional[IO] = None, rate: Optional[float] = None) -> subprocess.Popen:
    """Start a node as its own process (``python -m pm_joint_ros.NAME``), in its own group.

    ``overrides``: Parameters, or ``name:=value`` strings as ``-p`` takes them; ``env``: variables
    set for the node on top of this process's; ``output``: where its stdout and stderr go (this
    process's if None; ``subprocess.DEVNULL`` for nowhere); ``rate``: ``control_rate`` and
    ``publish_rate`` in Hz, before the overrides.
    """
    args = [sys.executable, '-m', f'pm_joint_ros.{name}', '--ros-args', '--params-file',
            str(scenario_file)]
    if rate is not None:
        overrides = (f'control_rate:={rate}', f'publish_rate:={rate}', *overrides)
    for p in overrides:
        if isinstance(p, Parameter):
            p = f'{p.name}:={str(p.value).lower() if isinstance(p.value, bool) else p.value}'
        args += ['-p', p]
    environ = {**os.environ, **(env or {})}
    if domain_id is not None:
        environ['ROS_DOMAIN_ID'] = str(domain_id)
    return subprocess.Popen(args, env=environ, start_new_session=True, stdout=output,
                            stderr=None if output is None else subprocess.STDOUT)


def check_children(children: Sequence[subprocess.Popen]) -> None:
    for child in children:
        if child.poll() is not None:
            raise RuntimeError(f'{child.args[2]} exited with status {child.returncode}')


def stop_children(children: Sequence[subprocess.Popen]) -> None:
    """SIGTERM to each child's process group (docs/design.md §8), then SIGKILL if it lingers.

    Not SIGINT: a child still in its interpreter's first imports, before it takes the signals
    over, would end with a KeyboardInterrupt traceback; SIGTERM's default action ends it quietly,
    and once it has taken the signals over SIGTERM stops it as SIGINT would.
    """
    for child in children:
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGTERM)
    for child in children:
        try:
            child.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()
