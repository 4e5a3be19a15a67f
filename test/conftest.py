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

"""Fixtures of the whole suite (no ROS here: the core's tests run without rclpy).

With ``PM_JOINT_ROS_NO_ROS`` set (tools/run_tests.sh does, for test/core), ``import rclpy``
raises ImportError before anything is imported: here, not in the runner's process, so that every
pytest-xdist worker has it too.
"""
import os
import sys

if os.environ.get('PM_JOINT_ROS_NO_ROS'):
    sys.modules['rclpy'] = None

import pytest  # noqa: E402

from scenario_runs import load_every_scenario  # noqa: E402


@pytest.fixture(scope='session')
def scenarios() -> dict:
    """Every scenario file of config/, loaded once, by stem."""
    return load_every_scenario()
