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

"""The ``main`` of every node: init, spin, shut down in ``finally``, user errors in one line."""
from __future__ import annotations

import signal
import sys
from typing import Callable, List, Optional

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from ..core.parameters import ParameterError
from ..core.scenarios import read_parameter_file
from .interface import keep_discovery_local


def parameter_files(args: List[str]) -> List[str]:
    """The files given with ``--params-file`` in a command line."""
    return [args[i + 1] for i, arg in enumerate(args[:-1]) if arg == '--params-file']


def run_node(name: str, make_node: Callable[[], Node], args: Optional[List[str]] = None) -> int:
    """Run one node until Ctrl-C or shutdown; 0 on a clean end, 2 on a user error.

    Parameter files are checked first, so that a missing or malformed file is said in one line
    naming it (rcl's own parser would print a long traceback).
    """
    argv = sys.argv if args is None else args
    keep_discovery_local()
    files = parameter_files(argv)
    node = None
    try:
        for path in files:
            read_parameter_file(path)
        rclpy.init(args=argv)
        try:
            node = make_node()
        except ParameterError as err:
            raise ParameterError(', '.join(files + [str(err)])) from None
        rclpy.spin(node)
    except ParameterError as err:
        print(f'{name}: {err}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        ignore_further_interrupts()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def ignore_further_interrupts() -> None:
    """Let the clean-up finish (a recorder closing its bag) whatever Ctrl-C comes now.

    One Ctrl-C can reach Python twice, through rclpy's handler and as a KeyboardInterrupt
    still pending, which ``signal.signal`` raises before it sets the new handler.
    """
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
