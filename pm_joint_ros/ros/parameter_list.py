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

"""Every node's parameters, by node; ``python -m pm_joint_ros.ros.parameter_list`` prints them.

That output is ``docs/parameters.md`` (a test holds it current).
"""
import sys

from ..core.parameter_fields import parameters_markdown
from ..core.parameters import CONTROLLER_CLASSES, PLANT_CLASSES
from .recorder import RecorderOptions

NODE_PARAMETER_CLASSES = {'controller': CONTROLLER_CLASSES, 'plant': PLANT_CLASSES,
                          'recorder': (RecorderOptions,)}

if __name__ == '__main__':
    sys.stdout.write(parameters_markdown(NODE_PARAMETER_CLASSES))
