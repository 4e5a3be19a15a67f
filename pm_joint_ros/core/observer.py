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

"""The controller's view of the state: the measured velocity, or an extended-state observer's.

docs/actuator_sensor.md. A joint without a velocity sensor publishes only a quantized,
possibly late angle. Differentiating it does not work here: the robust term (22) has a local gain
of hundreds of volts per rad/s, and one count of a 16-bit encoder in one period is 0.1 rad/s. The
observer uses instead what the controller knows: the output its law intends, ``v = u_dc + u_dr``
(13), (22) (scaled by the anti-windup's ``sigma`` when the command is clipped), through the model

    theta'' = b_n v + f,    f' = 0 (the lumped rest: g(y), d, (b0 - b_n) v, the dead-zone error)

sampled exactly with the output held (ZOH), state ``z = [theta, theta', f]``:

    z_{j+1} = A z_j + B v_j,   A = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]],   B = b_n [T^2/2, T, 0]

The measurement at instant k is the angle of instant j = k - d (d = the known delay). Each step:

    z_j   <- z_j + L dz(y_k - z_j[0])         correction; dz: dead-zone of width `deadband`
    x_hat  = A^d z_j + sum A^(d-1-i) B v_{j+i} prediction to instant k through the stored outputs
    (the law runs on x_hat)
    z_{j+1} = A z_j + B v_j                   time update with the output of instant j

L places the three eigenvalues of the error dynamics ``A (I - L C)`` at ``exp(-bandwidth T)``.
The dead-zone on the innovation (about half a count) keeps the quantization's last count from
driving the velocity estimate; between counts the estimate runs open-loop on the model.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import Enum
from operator import attrgetter
from typing import Any, Deque, Sequence, Tuple, Union

import numpy as np

from .control_law import ControlLaw, ControlOutput, OracleInverse
from .operations import ONE_RUN, Ops, Runs
from .parameter_fields import check_fields, parameter
from .reference import ReferenceSample
from .safeguard import SafeguardedController


class VelocitySource(str, Enum):
    """Where the law's velocity comes from."""

    MEASURED = 'measured'     # joint_states' velocity (refused when there is none)
    OBSERVER = 'observer'     # the extended-state observer below, from the angle alone


@dataclass(frozen=True)
class ObserverSettings:
    """Where the law's velocity comes from, and the observer's settings (fixed once started)."""

    velocity_source: str = parameter(VelocitySource.MEASURED.value, "Velocity of the law: "
                                     "measured (joint_states' velocity; a state without one is "
                                     'refused) or observer (extended-state observer on the '
                                     'measured angle; the law then also uses its angle, '
                                     'predicted over observer_delay)',
                                     choices=tuple(x.value for x in VelocitySource))
    bandwidth: float = parameter(40.0, "observer: the error dynamics' triple eigenvalue is "
                                 'exp(-observer_bandwidth T)', unit='rad/s', low=1e-3, high=1e5,
                                 name='observer_bandwidth')
    input_gain: float = parameter(1.0, "observer: nominal input gain b_n of theta'' = b_n v + f "
                                  "(at or below the loop's b0 m q)", unit='rad/s^2/V',
                                  low=-1e4, high=1e4, name='observer_input_gain')
    deadband: float = parameter(0.0, 'observer: dead-zone on the innovation (about half an '
                                'encoder count)', unit='rad', low=0.0, high=1.0,
                                name='observer_deadband')
    delay: int = parameter(0, 'observer: the known measurement delay, predicted over',
                           unit='control periods', low=0, high=1000, name='observer_delay')
    inverse_from_intended: bool = parameter(False, 'observer, adaptive_inverse: the inverse '
                                            'learns from the filtered error of a second observer '
                                            'driven by the intended output (u_dc + u_dr) sigma '
                                            'instead of D_hat(u)',
                                            name='observer_inverse_from_intended')

    def __post_init__(self) -> None:
        check_fields(self)


def observer_matrices(settings: ObserverSettings, period: float
                      ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, L) of the sampled model and the correction gain (Ackermann on A - (A L) C)."""
    t = period
    a = np.array([[1.0, t, 0.5 * t * t], [0.0, 1.0, t], [0.0, 0.0, 1.0]])
    b = settings.input_gain * np.array([0.5 * t * t, t, 0.0])
    c = np.array([1.0, 0.0, 0.0])
    pole = math.exp(-settings.bandwidth * t)
    eye = np.eye(3)
    phi = (a - pole * eye) @ (a - pole * eye) @ (a - pole * eye)       # (z - pole)^3 at A
    observability = np.vstack([c, c @ a, c @ a @ a])
    predictor_gain = phi @ np.linalg.solve(observability, np.array([0.0, 0.0, 1.0]))
    return a, b, np.linalg.solve(a, predictor_gain)                     # L = A^-1 (A L)


class ExtendedStateObserver:
    """z = [theta, theta', f] of the instant the newest measurement was taken.

    It keeps the outputs applied since, to predict over the delay. One run's (``ops``
    ``ONE_RUN``), or B runs' of one delay over a leading axis (``stacked``).
    """

    def __init__(self, settings: ObserverSettings = ObserverSettings()) -> None:
        self.ops: Ops = ONE_RUN
        self.settings: Any = settings
        self._setup(settings.delay)

    @classmethod
    def stacked(cls, observers: Sequence[ExtendedStateObserver]) -> ExtendedStateObserver:
        """B observers of one delay as one, each as it is now."""
        delays = {o.settings.delay for o in observers}
        if len(delays) != 1:
            raise ValueError('a batch of observers has one delay')
        batch = cls.__new__(cls)
        batch.ops = ops = Runs(len(observers))
        batch.settings = tuple(o.settings for o in observers)
        batch._setup(delays.pop())
        batch.z = ops.gather(observers, attrgetter('z'))
        batch.started = all(o.started for o in observers)
        batch._outputs = deque(ops.gather(observers, lambda o: o._outputs[i])
                               for i in range(batch._delay))
        return batch

    def _setup(self, delay: int) -> None:
        self._delay = delay
        self._deadband = self.ops.gather(self.settings, attrgetter('deadband'))
        self._narrowed = bool(np.any(np.greater(self._deadband, 0.0)))
        self._period = 0.0
        self.reset()

    def reset(self) -> None:
        self.z = self.ops.array(3)
        self.started = False
        # outputs applied at the instants j .. k-1 (before the start: 0, the joint at rest)
        self._outputs: Deque[Any] = deque([self.ops.zeros()] * self._delay)

    def finite(self) -> bool:
        return bool(np.isfinite(self.z).all())

    def _matrices(self, period: float) -> None:
        if period != self._period:
            self._a, self._b, self._l = self.ops.gather(
                self.settings, lambda settings: observer_matrices(settings, period))
            self._period = period

    def estimate(self, position: Any, period: float) -> Tuple[Any, Any]:
        """Correct with the angle measured now, then (theta, theta') predicted to now."""
        ops = self.ops
        self._matrices(period)
        if not self.started:              # at rest at the first measured angle
            self.z = ops.array(3)
            self.z[..., 0] = position
            self.started = True
        z = self.z
        innovation = position - ops.components(z)[0]
        if self._narrowed:
            width = self._deadband
            innovation = ops.where(width > 0.0, ops.copysign(
                ops.maximum(abs(innovation) - width, 0.0), innovation), innovation)
        z = self.z = ops.where_rows(innovation != 0.0, z + self._l * ops.per_run(innovation), z)
        x = z
        for v in self._outputs:           # predict over the known delay
            x = ops.matrix_vector(self._a, x) + self._b * ops.per_run(v)
        angle, velocity = ops.components(x)[:2]
        return angle, velocity

    def advance(self, output: Any) -> None:
        """The output intended for this instant: store it, move z on by one instant."""
        ops = self.ops
        self._outputs.append(output)
        v = self._outputs.popleft()
        self.z = ops.matrix_vector(self._a, self.z) + self._b * ops.per_run(v)


Law = Union[ControlLaw, OracleInverse, SafeguardedController]


class MissingVelocity(ValueError):
    """A state without a velocity, given to a controller whose velocity_source is measured."""


class StateEstimatingController:
    """The law fed by the controller's view of the state: measured, or from the observer.

    With the observer the law receives the observer's angle and velocity predicted to the
    present; the observer is driven by the output the law expects for its command: the
    estimated dead-zone's ``D_hat(u)`` (adaptive_inverse), the true ``D(u)`` (the oracle), else
    the intended output ``(u_dc + u_dr) sigma``. One run's, or B runs' (``stacked``).
    """

    def __init__(self, law: Law, settings: ObserverSettings = ObserverSettings()) -> None:
        self.ops: Ops = ONE_RUN
        self.law = law
        self.observer = ExtendedStateObserver(settings) \
            if settings.velocity_source == VelocitySource.OBSERVER.value else None
        # the second observer of inverse_from_intended (adaptive_inverse only): its model does
        # not contain the inverse's estimate D_hat, so an estimate error shows in its r with the
        # sign that corrects it (with D_hat in the model the error is partly explained away
        # and the breakpoints ratchet outward on a plant with a restoring spring)
        self.intended = ExtendedStateObserver(settings) \
            if self.observer is not None and settings.inverse_from_intended \
            and getattr(law, 'deadzone_inverse', None) is not None else None

    @classmethod
    def stacked(cls, controllers: Sequence[StateEstimatingController], law: Law
                ) -> StateEstimatingController:
        """B controllers as one, around ``law``: their laws as one (``ControlLaw.stacked``)."""
        first = controllers[0]
        batch = cls.__new__(cls)
        batch.ops = Runs(len(controllers))
        batch.law = law
        batch.observer = None if first.observer is None else \
            ExtendedStateObserver.stacked([c.observer for c in controllers])
        batch.intended = None if first.intended is None else \
            ExtendedStateObserver.stacked([c.intended for c in controllers])
        return batch

    @property
    def needs_velocity(self) -> bool:
        """Whether a state must carry a velocity (velocity_source measured)."""
        return self.observer is None

    def norms(self) -> Any:
        return self.law.norms()

    def reset(self) -> None:
        """Everything back to its start: the law's adaptive state and the observers."""
        self.law.reset()
        if self.observer is not None:
            self.observer.reset()
        if self.intended is not None:
            self.intended.reset()

    def step(self, y1: Any, y2: Any, ref: ReferenceSample, dt: float) -> ControlOutput:
        if self.observer is None:
            if y2 is None:
                raise MissingVelocity('the state has no velocity and velocity_source is '
                                      "'measured'")
            return self.law.step(y1, y2, ref, dt)
        position, velocity = self.observer.estimate(y1, dt)
        if self.intended is None:
            out = self.law.step(position, velocity, ref, dt)
        else:
            p2, v2 = self.intended.estimate(y1, dt)
            k = self.law.coefficients(dt).k
            out = self.law.step(position, velocity, ref, dt,
                                k * (p2 - ref.position) + v2 - ref.velocity)
        intended = (out.u_dc + out.u_dr) * out.sigma
        if self.intended is not None:
            self.intended.advance(intended)
        self.observer.advance(self.ops.where(self.ops.isfinite(out.v_hat), out.v_hat, intended))
        return out
