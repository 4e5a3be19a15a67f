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

"""The PM joint plant of Sec. II, in normalized form and as the physical muscle pair.

State y = (y1, y2) = (theta, theta') in rad, rad/s. Both forms share the disturbance
d(y, t) = A_d sin(y1 + y2) cos(w_d t) and the fixed-step RK4 integrator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, Tuple

from .parameter_fields import check_fields, parameter

State = Tuple[float, float]


@dataclass(frozen=True)
class Disturbance:
    """d(y, t) = amplitude sin(y1 + y2) cos(frequency t), an acceleration (rad/s^2)."""

    amplitude: float = parameter(0.2, 'A_d of d = A_d sin(y1 + y2) cos(w_d t)', unit='rad/s^2',
                                 low=-1e3, high=1e3, dynamic=True, name='disturbance_amplitude')
    frequency: float = parameter(1.0, 'w_d of the disturbance', unit='rad/s', low=0.0,
                                 high=1e3, dynamic=True, name='disturbance_frequency')

    def __post_init__(self) -> None:
        check_fields(self)

    def __call__(self, y1: float, y2: float, t: float) -> float:
        if self.amplitude == 0.0:
            return 0.0
        return self.amplitude * math.sin(y1 + y2) * math.cos(self.frequency * t)


class Plant(Protocol):
    disturbance: Disturbance

    def held_input(self, v: float) -> Any:
        """What actuator output v, held over a period, puts into the joint (the same all along)."""

    def held_acceleration(self, y1: float, y2: float, held: Any, t: float) -> float:
        """theta'' for state (y1, y2), the ``held_input`` of the actuator output and time t."""

    def acceleration(self, y1: float, y2: float, v: float, t: float) -> float:
        """theta'' for state (y1, y2), actuator output v and time t."""

    def drive(self, y1: float, v: float) -> float:
        """The drive term that actuator output v produces at angle y1 (joint_states effort)."""


@dataclass(frozen=True)
class NormalizedPlant:
    """y2' = g(y) + b0 V + d(y, t) with g(y) = d1 y1 + d2 y2 (Sec. II-B)."""

    b0: float = parameter(2.0, 'Normalized form: input gain b0', unit='rad/s^2/V', low=1e-6,
                          high=1e4)
    d1: float = parameter(0.1, 'Normalized form: g = d1 y1 + d2 y2', unit='1/s^2', low=-1e4,
                          high=1e4)
    d2: float = parameter(0.65, 'Normalized form: g = d1 y1 + d2 y2', unit='1/s', low=-1e4,
                          high=1e4)
    disturbance: Disturbance = Disturbance()

    def __post_init__(self) -> None:
        check_fields(self)

    def held_input(self, v: float) -> float:
        """The drive b0 V, rad/s^2."""
        return self.b0 * v

    def held_acceleration(self, y1: float, y2: float, held: float, t: float) -> float:
        return self.d1 * y1 + self.d2 * y2 + held + self.disturbance(y1, y2, t)

    def acceleration(self, y1: float, y2: float, v: float, t: float) -> float:
        return self.held_acceleration(y1, y2, self.held_input(v), t)

    def drive(self, y1: float, v: float) -> float:
        """b0 V, rad/s^2."""
        return self.held_input(v)


@dataclass(frozen=True)
class MusclePair:
    """Physical constants of the antagonistic PM pair, eqs. (1)-(3), in SI units.

    Pressures in Pa, forces in N, voltages in V, lengths in m, inertia kg m^2,
    damping N m s/rad; ``kf1..kf3`` in m^2 (force per pressure), ``kf4`` in N.
    """

    k0: float = parameter(2e4, 'Physical: pressure per volt k0', unit='Pa/V', low=1e-6,
                          high=1e9)
    u0: float = parameter(5.0, 'Physical: preload voltage u0 (P_b0 = k0 u0)', unit='V',
                          low=0.0, high=1e4)
    kv: float = parameter(0.75, 'Physical: voltage distribution coefficient kv', low=1e-9,
                          high=1e6)
    kf1: float = parameter(7.1e-3, 'Physical: force factor kf1', unit='m^2', low=-1.0, high=1.0)
    kf2: float = parameter(-1.42e-2, 'Physical: force factor kf2', unit='m^2', low=-1.0,
                           high=1.0)
    kf3: float = parameter(4.41e-3, 'Physical: force factor kf3', unit='m^2', low=-1.0, high=1.0)
    kf4: float = parameter(0.0, 'Physical: force offset kf4', unit='N', low=-1e5, high=1e5)
    eps0: float = parameter(0.1, 'Physical: initial contraction ratio eps0', low=0.0, high=0.5)
    l0: float = parameter(0.4, 'Physical: initial muscle length l0', unit='m', low=1e-3,
                          high=10.0)
    radius: float = parameter(0.015, 'Physical: lever arm R of both muscles', unit='m',
                              low=1e-4, high=10.0)
    inertia: float = parameter(0.7, 'Physical: moment of inertia Ic', unit='kg m^2', low=1e-6,
                               high=1e4)
    damping: float = parameter(0.45, 'Physical: damping Kd', unit='N m s/rad', low=0.0,
                               high=1e4)

    def __post_init__(self) -> None:
        check_fields(self)

    def force_factor(self, eps: float) -> float:
        """kf1 eps^2 + kf2 eps + kf3: the force per unit pressure at contraction eps (1)."""
        return (self.kf1 * eps + self.kf2) * eps + self.kf3

    def linearized(self) -> Tuple[float, float, float]:
        """(b0, d1, d2) of the normalized form, from (1)-(3) at theta = 0, theta' = 0, V = 0.

        F1 - F2 = k0 u0 (f(eps1) - f(eps2)) + k0 kv V (f(eps1) + f(eps2)), with
        f(eps1) - f(eps2) = 2 R theta / l0 (2 kf1 eps0 + kf2) exactly and
        f(eps1) + f(eps2) = 2 f(eps0) + O(theta^2); T = R (F1 - F2),
        theta'' = (T - Kd theta') / Ic.
        """
        b0 = 2 * self.k0 * self.kv * self.radius * self.force_factor(self.eps0) / self.inertia
        d1 = (2 * self.k0 * self.u0 * self.radius**2 * (2 * self.kf1 * self.eps0 + self.kf2)
              / (self.l0 * self.inertia))
        d2 = -self.damping / self.inertia
        return b0, d1, d2


@dataclass(frozen=True)
class PhysicalPlant:
    """Ic theta'' + Kd theta' = R (F1 - F2) + Ic d(y, t), pressures clamped at 0 (1)-(3)."""

    muscles: MusclePair
    disturbance: Disturbance = Disturbance()
    maximum = staticmethod(max)     # the pressure clamp's max (per run in a batch: batch_plant)

    def pressures(self, v: float) -> Tuple[float, float]:
        """(P_b1, P_b2) before clamping: k0 u0 +- k0 kv V."""
        m = self.muscles
        base, delta = m.k0 * m.u0, m.k0 * m.kv * v
        return base + delta, base - delta

    def pressure_clamped(self, v: float) -> bool:
        """Whether actuator output v asks for a negative pressure in either muscle."""
        p1, p2 = self.pressures(v)
        return p1 < 0.0 or p2 < 0.0

    def held_input(self, v: float) -> Tuple[float, float]:
        """The muscles' pressures (P_b1, P_b2), clamped at 0 (2)."""
        p1, p2 = self.pressures(v)
        return self.maximum(p1, 0.0), self.maximum(p2, 0.0)

    def torque(self, y1: float, pressures: Tuple[float, float]) -> float:
        """R (F1 - F2) of the clamped pressures at angle y1, N m."""
        m = self.muscles
        shift = m.radius * y1 / m.l0
        f1 = pressures[0] * m.force_factor(m.eps0 + shift) + m.kf4      # (1)
        f2 = pressures[1] * m.force_factor(m.eps0 - shift) + m.kf4
        return m.radius * (f1 - f2)                                     # (3), r1 = r2 = R

    def drive(self, y1: float, v: float) -> float:
        """The muscles' torque R (F1 - F2), N m."""
        return self.torque(y1, self.held_input(v))

    def held_acceleration(self, y1: float, y2: float, held: Tuple[float, float],
                          t: float) -> float:
        m = self.muscles
        return (self.torque(y1, held) - m.damping * y2) / m.inertia + self.disturbance(y1, y2, t)

    def acceleration(self, y1: float, y2: float, v: float, t: float) -> float:
        return self.held_acceleration(y1, y2, self.held_input(v), t)


def rk4_step(plant: Plant, y1: float, y2: float, held: Any, t: float, h: float) -> State:
    """One classical RK4 step of y' = (y2, theta''), the ``held_input`` held over the step."""
    acc = plant.held_acceleration
    half = t + 0.5 * h
    k1p, k1v = y2, acc(y1, y2, held, t)
    k2p, k2v = y2 + 0.5 * h * k1v, acc(y1 + 0.5 * h * k1p, y2 + 0.5 * h * k1v, held, half)
    k3p, k3v = y2 + 0.5 * h * k2v, acc(y1 + 0.5 * h * k2p, y2 + 0.5 * h * k2v, held, half)
    k4p, k4v = y2 + h * k3v, acc(y1 + h * k3p, y2 + h * k3v, held, t + h)
    return (y1 + h / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p),
            y2 + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v))


def substeps(period: float, max_step: float) -> int:
    """How many equal RK4 steps of at most ``max_step`` make up one hold ``period``."""
    return max(1, math.ceil(period / max_step - 1e-9))


def advance(plant: Plant, state: State, v: float, t: float, period: float,
            max_step: float) -> State:
    """Integrate over one zero-order-hold period [t, t + period] with output v held."""
    n = substeps(period, max_step)
    h = period / n
    held = plant.held_input(v)
    y1, y2 = state
    for i in range(n):
        y1, y2 = rk4_step(plant, y1, y2, held, t + i * h, h)
    return y1, y2
