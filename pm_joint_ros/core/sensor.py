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

"""The joint's sensor, on the plant's side: what ``joint_states`` carries instead of the truth.

An encoder reads the angle with a resolution (quantization) and some noise, a number of whole
control periods late; a joint may have no velocity sensor at all (docs/actuator_sensor.md).

    y1_meas(t_k) = Q(theta(t_{k-d}) + n_{k-d}),   Q(x) = res round(x / res)
    y2_meas(t_k) = theta'(t_{k-d})  if velocity_measured, else none

with ``n`` white Gaussian noise of standard deviation ``position_noise`` (seeded by
``sensor_seed``) and ``d = measurement_delay``. Before ``d`` samples exist the sensor repeats its
first one (the joint at rest in its initial state before the start). The exact sensor (resolution
0, noise 0, delay 0, velocity measured) returns the true state itself, bit for bit.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Deque, NamedTuple, Optional

import numpy as np

from .parameter_fields import check_fields, parameter


@dataclass(frozen=True)
class SensorModel:
    """Settings of the sensor (plant parameters; fixed once started)."""

    position_resolution: float = parameter(0.0, 'Encoder resolution: the published angle is '
                                           'rounded to a multiple of it; 0 means exact',
                                           unit='rad', low=0.0, high=1.0)
    position_noise: float = parameter(0.0, 'Standard deviation of white noise added to the '
                                      'angle before rounding', unit='rad', low=0.0, high=1.0)
    measurement_delay: int = parameter(0, 'joint_states carries the measurement taken this many '
                                       'control periods earlier (in wall-clock time: this many '
                                       'published states)', low=0, high=1000)
    velocity_measured: bool = parameter(True, 'Whether the joint has a velocity sensor; false: '
                                        'joint_states carries an empty velocity array')
    seed: int = parameter(0, 'Seed of the angle noise', low=0, high=2**31 - 1,
                          name='sensor_seed')

    def __post_init__(self) -> None:
        check_fields(self)

    @property
    def exact(self) -> bool:
        return (self.position_resolution == 0.0 and self.position_noise == 0.0
                and self.measurement_delay == 0 and self.velocity_measured)


class Measurement(NamedTuple):
    """What joint_states carries: the angle, and the velocity if there is a velocity sensor."""

    position: float
    velocity: Optional[float]


class Sensor:
    """Turns the true state at each control instant into the measurement published then."""

    def __init__(self, model: SensorModel = SensorModel()) -> None:
        self.model = model
        self.reset()

    def reset(self) -> None:
        self._rng = np.random.default_rng(self.model.seed)
        self._queue: Deque[Measurement] = deque()

    def _sample(self, y1: float, y2: float) -> Measurement:
        m = self.model
        position = y1
        if m.position_noise > 0.0:
            position += m.position_noise * float(self._rng.standard_normal())
        if m.position_resolution > 0.0:
            position = m.position_resolution * round(position / m.position_resolution)
        return Measurement(position, y2 if m.velocity_measured else None)

    def measure(self, y1: float, y2: float) -> Measurement:
        """The measurement published at this instant, from the true state (y1, y2) now."""
        if self.model.exact:
            return Measurement(y1, y2)
        sample = self._sample(y1, y2)
        queue = self._queue
        if not queue:                        # before the start: the first sample, d times
            queue.extend([sample] * self.model.measurement_delay)
        queue.append(sample)
        return queue.popleft()
