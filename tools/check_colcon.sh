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

# Build the package with colcon (from PyPI, against the venv's ROS 2 wheels) in a scratch
# workspace, check the installed layout that `ros2 run` relies on, and run the installed plant
# and recorder.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
.venv/bin/python -m pip install --quiet --disable-pip-version-check colcon-common-extensions==0.3.0
ws="$(mktemp -d)"
trap 'rm -rf "$ws"' EXIT
mkdir -p "$ws/src/pm_joint_ros"
git ls-files -z | xargs -0 -I{} cp --parents {} "$ws/src/pm_joint_ros/"
source .venv/bin/activate
export AMENT_PREFIX_PATH="$VIRTUAL_ENV"
(cd "$ws" && colcon build --event-handlers console_cohesion- > build.log 2>&1) || { cat "$ws/build.log"; exit 1; }
prefix="$ws/install/pm_joint_ros"
for exe in plant controller sil study sweep tune identify bench record plot; do
    test -x "$prefix/lib/pm_joint_ros/$exe" || { echo "missing lib/pm_joint_ros/$exe"; exit 1; }
done
test -f "$prefix/share/ament_index/resource_index/packages/pm_joint_ros"
test -f "$prefix/share/pm_joint_ros/package.xml"
test -f "$prefix/share/pm_joint_ros/config/case1_deadzone.yaml"
test -f "$prefix/share/pm_joint_ros/config/fastdds.xml"
set +u
source "$ws/install/setup.bash"
set -u
export AMENT_PREFIX_PATH="$AMENT_PREFIX_PATH:$VIRTUAL_ENV"     # docs/design.md §8: keep the venv on it
export ROS_DOMAIN_ID=77
log="$ws/plant.log"
status=0
(cd "$ws" && timeout --preserve-status -s INT 3 "$prefix/lib/pm_joint_ros/plant" --ros-args \
    --params-file "$prefix/share/pm_joint_ros/config/case1_deadzone.yaml" > "$log" 2>&1) || status=$?
cat "$log"
[ "$status" -eq 0 ] || { echo "installed plant exited with $status after SIGINT"; exit 1; }
grep -q '\[plant\]: normalized plant' "$log" || { echo "installed plant did not start"; exit 1; }
status=0
(cd "$ws" && timeout --preserve-status -s INT 5 "$prefix/lib/pm_joint_ros/record" --ros-args \
    -p output:="$ws/bag" > "$log" 2>&1) || status=$?
cat "$log"
[ "$status" -eq 0 ] || { echo "installed record exited with $status after SIGINT"; exit 1; }
test -f "$ws/bag/metadata.yaml" || { echo "installed record left no closed bag"; exit 1; }
python - "$ws" <<'PY'
import sys
from ament_index_python.packages import get_package_prefix, get_package_share_directory
assert get_package_prefix('pm_joint_ros') == sys.argv[1] + '/install/pm_joint_ros'
print('colcon: pm_joint_ros registered at', get_package_share_directory('pm_joint_ros'))
PY
(cd "$ws" && "$prefix/lib/pm_joint_ros/study" --scenario case1_deadzone --controller pd:default \
    --duration 0.1 --no-figures --out "$ws/study" > /dev/null)   # finds config/ via the index
test -f "$ws/study/study.json"
echo "colcon build: layout and installed plant OK"
