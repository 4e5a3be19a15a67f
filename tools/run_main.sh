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

# First command of the README: set up .venv and run the main job, a complete SIL run of the
# paper's scenario (Case 1 with dead-zone, 20 s, simulated-time lockstep), recorded. The run
# folder results/sil/case1_deadzone/ gets the bag, the figure, metrics.json and report.md
# (a bag of an earlier main job there is replaced). Arguments go to `sil` (e.g. --duration 5).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
rm -rf results/sil/case1_deadzone/bag
exec .venv/bin/sil config/case1_deadzone.yaml --record "$@"
