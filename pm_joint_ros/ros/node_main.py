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

"""The ``main`` of every node: init, spin, shut down in ``finally``, user errors in one line.

SIGINT and SIGTERM stop a node between two spins (core/stop_request.py), not through rclpy's own
handler: that one shuts the context down under a running executor, which can end a node with a
traceback from ``take_message`` and leaves a recorder no way to take what is still queued.
"""
from __future__ import annotations

import sys
from typing import Callable, List, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..core.parameter_fields import ParameterSpec
from ..core.parameters import ParameterError
from ..core.scenarios import read_parameter_file
from ..core.stop_request import claim_stop_request, ignore_further_signals
from .interface import keep_discovery_local

SPIN_PERIOD = 0.1     # s: the longest a spin waits, so the longest a signal waits to be seen


def parameter_files(args: List[str]) -> List[str]:
    """The files given with ``--params-file`` in a command line."""
    return [args[i + 1] for i, arg in enumerate(args[:-1]) if arg == '--params-file']


def wants_help(argv: Sequence[str]) -> bool:
    """``-h`` or ``--help`` among the command's own arguments (those before ``--ros-args``)."""
    own = argv[1:argv.index('--ros-args')] if '--ros-args' in argv else argv[1:]
    return bool({'-h', '--help'} & set(own))


def usage(name: str, specs: Sequence[ParameterSpec]) -> str:
    """What ``--help`` prints: the command line and the node's parameters (docs/parameters.md)."""
    lines = [f'usage: ros2 run pm_joint_ros {name} [--ros-args [--params-file FILE] '
             '[-p NAME:=VALUE] [-r FROM:=TO] ...]', '',
             'parameters (default, allowed values; "run time": may change with ros2 param set):']
    lines += [f"  {s.name} = {s.default!r}, {s.allowed}{', run time' if s.dynamic else ''}: "
              f'{s.text}' for s in specs]
    return '\n'.join(lines)


def run_node(name: str, make_node: Callable[[], Node], specs: Sequence[ParameterSpec],
             args: Optional[List[str]] = None) -> int:
    """Run one node until SIGINT, SIGTERM or shutdown; 0 on a clean end, 2 on a user error.

    Parameter files are checked first, so that a missing or malformed file is said in one line
    naming it (rcl's own parser would print a long traceback). Before the node is destroyed, a
    node with a ``drain()`` method is given the chance to take what its subscriptions still
    hold (the recorder writes it to its bag). ``--help`` prints the node's parameters (``specs``)
    and starts nothing.
    """
    argv = sys.argv if args is None else args
    if wants_help(argv):
        print(usage(name, specs))
        return 0
    keep_discovery_local()
    stop = claim_stop_request()
    files = parameter_files(argv)
    node = None
    try:
        for path in files:
            read_parameter_file(path)
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
        try:
            node = make_node()
        except ParameterError as err:
            raise ParameterError(', '.join(files + [str(err)])) from None
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        while not stop.requested and node.context.ok():
            executor.spin_once(timeout_sec=SPIN_PERIOD)
    except ParameterError as err:
        print(f'{name}: {err}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        ignore_further_signals()
        if node is not None:
            drain = getattr(node, 'drain', None)
            if drain is not None and node.context.ok():
                drain()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
