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

"""The recorder node as a command (``ros2 run pm_joint_ros record``, ``python -m``).

``main`` takes SIGINT and SIGTERM over before it imports the node (``pm_joint_ros.ros.recorder``;
rclpy and the node take about a second to import), so that a signal from the start is a stop.
"""
import sys
from typing import List, Optional

from .core.stop_request import stop_early


def main(args: Optional[List[str]] = None) -> int:
    stop_early()
    from .ros.recorder import main as run    # after stop_early, on purpose
    return run(args)


if __name__ == '__main__':
    sys.exit(main())
