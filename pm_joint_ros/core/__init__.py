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

"""ROS-free core: plant, dead-zone, reference, control laws, simulation and metrics.

Nothing in this package imports rclpy; the ROS nodes only translate between messages and it.

The joint
    ``model``: the normalized and the physical plant, RK4. ``deadzone``: the valve's limit and
    the dead-zone. ``sensor``: the encoder's noise, resolution and delay. ``reference``,
    ``trajectory``: what the joint is to follow.
The controller (each written once, for one run and for B runs over ``operations``)
    ``control_law``: the laws, presets, network sizes, the oracle. ``deadzone_inverse``: the
    adaptive inverse. ``observer``: the extended-state observer and the controller fed by it.
    ``network``: the sigmoid. ``safeguard``: the nodes' wrapper that keeps commands finite.
    ``closed_loop_watch``: when the node's law may adapt and when it starts again.
    ``operations``: the arithmetic of one run (``ONE_RUN``) and of B runs (``Runs``).
Runs and their numbers
    ``simulation``: ``simulate``, one closed loop. ``batch/``: B closed loops at once
    (``batch.simulation.simulate_batch``, ``batch.plant``: B plants, actuators and sensors).
    ``metrics``, ``run_samples``: what a run scored. ``study_runs``: the study's controllers and
    rows. ``uncertainty``, ``sweep_runs``: sweep files, their draws, their runs on a backend.
    ``recording``: a joint's commands and measured angles. ``identification``: its plant,
    dead-zone and sensor fitted to its recordings.
Parameters and files
    ``parameter_fields``: a parameter declared once as a dataclass field. ``parameters``: each
    node's parameters and the builders of the core's objects. ``scenarios``: scenario files.
    ``stop_request``: how a command takes its signals before its heavy imports.
"""
