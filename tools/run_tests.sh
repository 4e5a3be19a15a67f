#!/usr/bin/env bash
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

# Second command of the README: set up .venv and run the test suite in two parts. First the
# core's tests (test/core) with rclpy made unimportable (PM_JOINT_ROS_NO_ROS, test/conftest.py),
# which shows they need no ROS, a test file per worker on every core (pytest-xdist; a file's
# module fixtures, such as its long runs, are computed once); then the ROS tests (test/ros) and
# the lint tests, one at a time (wall-clock runs beside each other would judge the machine's
# load). Arguments go to both pytest runs (e.g. -m slow). A part that selects no test (pytest
# status 5) is not a failure; both selecting none is.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
statuses=()
for part in core ros; do
    status=0
    if [ "$part" = core ]; then
        PM_JOINT_ROS_NO_ROS=1 .venv/bin/python -m pytest test/core -n auto --dist loadfile "$@" \
            || status=$?
    else
        .venv/bin/python -m pytest test/ros test/test_lint.py "$@" || status=$?
    fi
    [ "$status" -eq 0 ] || [ "$status" -eq 5 ] || exit "$status"
    statuses+=("$status")
done
[ "${statuses[*]}" != "5 5" ] || { echo "run_tests.sh: no test selected"; exit 5; }
