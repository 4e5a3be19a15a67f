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

"""The plant node's side of B closed loops: plants, actuators and sensors as arrays of B runs.

Each class holds one value per run of its scalar class's fields and computes, per run, what the
scalar method computes, operation for operation (``operations`` for what numpy does otherwise).
Where a scalar method is plain arithmetic on its fields it is the batch's method itself
(``NormalizedPlant.held_input`` and ``.held_acceleration``, ``PhysicalPlant.pressures``,
``.torque`` and ``.held_acceleration``, ``MusclePair.force_factor``), and the plants go through
the scalar RK4 integrator itself (``model.advance``).
"""
from __future__ import annotations

import dataclasses
import math
from operator import attrgetter
from typing import List, Sequence, Tuple, Union

import numpy as np

from ..deadzone import Actuator
from ..model import Disturbance, MusclePair, NormalizedPlant, PhysicalPlant, Plant
from ..operations import column, py_max, py_min
from ..sensor import SensorModel


def fields(items: Sequence, *names: str) -> List[np.ndarray]:
    """Per name, the arrays of that attribute of every item (one value per run)."""
    return [column(map(attrgetter(name), items)) for name in names]


class BatchFields:
    """One array per run of each dataclass field of ``items`` (all of one class)."""

    def __init__(self, items: Sequence) -> None:
        for f in dataclasses.fields(items[0]):
            if f.type in ('float', float):
                setattr(self, f.name, column(getattr(item, f.name) for item in items))


class BatchDeadZone(BatchFields):
    """B ``DeadZone``: ``output`` and ``inverse`` per run."""

    def output(self, u: np.ndarray) -> np.ndarray:
        return np.where(u <= self.lower, self.slope_lower * (u - self.lower),
                        np.where(u >= self.upper, self.slope_upper * (u - self.upper), 0.0))

    def inverse(self, v: np.ndarray) -> np.ndarray:
        return np.where(v > 0.0, self.upper + v / self.slope_upper,
                        np.where(v < 0.0, self.lower + v / self.slope_lower, 0.0))


class BatchActuator:
    """``Actuator.output`` per run: V = D(sat(u)), no limit as an infinite one."""

    def __init__(self, actuators: Sequence[Actuator]) -> None:
        self.deadzone = BatchDeadZone([a.deadzone for a in actuators])
        self.limit = column(a.limit if a.has_limit else math.inf for a in actuators)
        self.limited = any(a.has_limit for a in actuators)
        self.low = -self.limit

    def output(self, u: np.ndarray) -> np.ndarray:
        if self.limited:
            u = py_min(py_max(u, self.low), self.limit)
        return self.deadzone.output(u)


class BatchDisturbance(BatchFields):
    """B ``Disturbance``, called per run."""

    def __init__(self, disturbances: Sequence[Disturbance]) -> None:
        super().__init__(disturbances)
        self.off = self.amplitude == 0.0
        self.none, self.some_off = bool(self.off.all()), bool(self.off.any())
        self.one_frequency = bool((self.frequency == self.frequency[0]).all())

    def __call__(self, y1: np.ndarray, y2: np.ndarray, t):
        """d per run at time t: one instant, or an array of one per run (identification)."""
        if self.none:
            return 0.0
        # numpy's float64 sin and cos call libm as math does (its tanh is vectorized, operations)
        wave = math.cos(self.frequency[0] * t) if self.one_frequency and isinstance(t, float) \
            else np.cos(self.frequency * t)
        d = self.amplitude * np.sin(y1 + y2) * wave
        return np.where(self.off, 0.0, d) if self.some_off else d


class BatchMuscles(BatchFields):
    """B ``MusclePair``: their constants as arrays; the force factor (1) is theirs."""

    force_factor = MusclePair.force_factor


class BatchNormalizedPlant(BatchFields):
    """B ``NormalizedPlant``: b0, d1, d2 arrays; ``held_input``, ``held_acceleration``: theirs."""

    physical = False
    held_input = NormalizedPlant.held_input
    held_acceleration = NormalizedPlant.held_acceleration

    def __init__(self, plants: Sequence[NormalizedPlant]) -> None:
        super().__init__(plants)
        self.disturbance = BatchDisturbance([p.disturbance for p in plants])


class BatchPhysicalPlant:
    """B ``PhysicalPlant`` (1)-(3): their pressures, torque, drive and acceleration."""

    physical = True
    pressures = PhysicalPlant.pressures
    held_input = PhysicalPlant.held_input
    torque = PhysicalPlant.torque
    held_acceleration = PhysicalPlant.held_acceleration
    drive = PhysicalPlant.drive
    maximum = staticmethod(py_max)

    def __init__(self, plants: Sequence[PhysicalPlant]) -> None:
        self.muscles = BatchMuscles([p.muscles for p in plants])
        self.disturbance = BatchDisturbance([p.disturbance for p in plants])

    def pressure_clamped(self, v: np.ndarray) -> np.ndarray:
        """Per run whether v asks for a negative pressure in either muscle."""
        p1, p2 = self.pressures(v)
        return (p1 < 0.0) | (p2 < 0.0)


def batch_plant(plants: Sequence[Plant]) -> Union[BatchNormalizedPlant, BatchPhysicalPlant]:
    """The batch of B plants of one form."""
    physical = isinstance(plants[0], PhysicalPlant)
    if any(isinstance(p, PhysicalPlant) != physical for p in plants):
        raise ValueError('a batch has plants of one form')
    return BatchPhysicalPlant(plants) if physical else BatchNormalizedPlant(plants)


NOISE_BLOCK = 1024    # standard normals drawn at a time per noisy run


class BatchSensor:
    """``Sensor.measure`` per run: noise, quantization, delay; each run its own generator.

    A run's noise comes from ``default_rng(sensor_seed)`` as in ``Sensor``, drawn NOISE_BLOCK at a
    time: the same sequence as one draw per step. The delayed sample of instant k is that of
    instant ``max(k - d, 0)``, as the scalar queue primed with d copies of the first gives.
    """

    def __init__(self, models: Sequence[SensorModel]) -> None:
        self.exact = all(m.exact for m in models)
        self.noise, self.resolution = fields(models, 'position_noise', 'position_resolution')
        self.delay = np.array([m.measurement_delay for m in models])
        self.size = int(self.delay.max()) + 1
        # one delay for all: the delayed samples are one row of the ring, else one per run
        self.one_delay = bool((self.delay == self.delay[0]).all())
        self.every_quantized = bool((self.resolution > 0.0).all())
        self._rngs = [np.random.default_rng(m.seed) if m.position_noise > 0.0 else None
                      for m in models]
        self.noisy = any(rng is not None for rng in self._rngs)
        self._normals = np.zeros((len(models), NOISE_BLOCK))
        self._positions = np.zeros((self.size, len(models)))
        self._velocities = np.zeros((self.size, len(models)))
        self._runs = np.arange(len(models))

    def measure(self, k: int, y1: np.ndarray, y2: np.ndarray
                ) -> Tuple[np.ndarray, np.ndarray]:
        """The angle and velocity published at instant k, from the true state now."""
        if self.exact:
            return y1, y2
        position = y1
        if self.noisy:
            if k % NOISE_BLOCK == 0:
                for i, rng in enumerate(self._rngs):
                    if rng is not None:
                        self._normals[i] = rng.standard_normal(NOISE_BLOCK)
            position = np.where(self.noise > 0.0,
                                position + self.noise * self._normals[:, k % NOISE_BLOCK],
                                position)
        res = self.resolution
        # round() gives an int: its zero has no sign, rint's has (+ 0.0 drops it)
        quantized = res * (np.rint(position / res) + 0.0)
        position = quantized if self.every_quantized else np.where(res > 0.0, quantized, position)
        if self.size == 1:
            return position, y2
        self._positions[k % self.size] = position
        self._velocities[k % self.size] = y2
        if self.one_delay:
            row = max(k - int(self.delay[0]), 0) % self.size
            return self._positions[row].copy(), self._velocities[row].copy()
        slot = np.maximum(k - self.delay, 0) % self.size
        return self._positions[slot, self._runs], self._velocities[slot, self._runs]
