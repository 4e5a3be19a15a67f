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
# core's tests (test/core) with rclpy made unimportable, which shows they need no ROS; then the
# ROS tests (test/ros) and the lint tests. Arguments go to both pytest runs (e.g. -m slow).
# A part that selects no test (pytest status 5) is not a failure; both selecting none is.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
statuses=()
core_tests="import sys, pytest
sys.modules['rclpy'] = None          # import rclpy now raises ImportError
sys.exit(pytest.main(['test/core', *sys.argv[1:]]))"
for part in core ros; do
    status=0
    if [ "$part" = core ]; then
        # python -c, not a script on stdin: the sweep's Dask workers are spawned processes,
        # which re-import a main module that has a file ('<stdin>' has none)
        .venv/bin/python -c "$core_tests" "$@" || status=$?
    else
        .venv/bin/python -m pytest test/ros test/test_lint.py "$@" || status=$?
    fi
    [ "$status" -eq 0 ] || [ "$status" -eq 5 ] || exit "$status"
    statuses+=("$status")
done
[ "${statuses[*]}" != "5 5" ] || { echo "run_tests.sh: no test selected"; exit 5; }
