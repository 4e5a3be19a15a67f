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

"""``python -m pm_joint_ros.plant``: the plant-simulator node (``pm_joint_ros.ros.plant``)."""
import sys

from .core.stop_request import stop_early

if __name__ == '__main__':
    stop_early()     # a signal during the imports below (a second) is a stop too
from .ros.plant import main  # noqa: E402

if __name__ == '__main__':
    sys.exit(main())
