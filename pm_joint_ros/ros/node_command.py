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

"""The command of a node (``ros2 run pm_joint_ros plant``): the signals first, then the node.

A console script imports the command's module, then calls its ``main``. This module imports
neither rclpy nor numpy, so ``main`` takes SIGINT and SIGTERM over (core/stop_request.py) before
rclpy and the node load, the slow part of a start (docs/design.md §8), and a signal from the
start is a stop, not a traceback.
"""
from __future__ import annotations

import importlib
from typing import Callable, List, Optional

from ..core.stop_request import stop_early

NodeMain = Callable[[Optional[List[str]]], int]


def node_command(module: str) -> NodeMain:
    """The ``main`` of the command that runs the ``main`` of ``pm_joint_ros.ros.MODULE``."""
    def main(args: Optional[List[str]] = None) -> int:
        stop_early()
        return importlib.import_module(f'{__package__}.{module}').main(args)
    return main
