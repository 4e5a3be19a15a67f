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

"""A recording of a joint: the commands sent and the angles measured, per control instant.

What ``identify`` fits (core/identification.py) and what a bag gives (ros/bag.py
``read_recording``); numpy only, so that reading a bag does not import the fit's SciPy.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np


@dataclass(frozen=True)
class Recording:
    """One recording of a joint: per control instant t_k the command u_k and the angle m_k."""

    name: str
    t: np.ndarray           # s
    command: np.ndarray     # V, voltage_command
    position: np.ndarray    # rad, joint_states as measured
    velocity_measured: bool = False

    @property
    def period(self) -> float:
        return float(np.median(np.diff(self.t)))

    def split(self, validation: float) -> Tuple['Recording', 'Recording']:
        """The first part to fit and the last ``validation`` fraction held out."""
        n = int(round(len(self.t) * (1.0 - validation)))
        head = Recording(self.name, self.t[:n], self.command[:n], self.position[:n],
                         self.velocity_measured)
        tail = Recording(self.name, self.t[n:], self.command[n:], self.position[n:],
                         self.velocity_measured)
        return head, tail
