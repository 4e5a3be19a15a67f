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

"""Grey-box identification of the joint and its dead-zone from recordings (docs/identification.md).

A recording holds what a real joint gives: the command u_k sent at t_k and the angle m_k that
joint_states carried then. The model is the package's own: V_k = D(sat(u_k)) (``Actuator``),
held over [t_k, t_k+1] and integrated by ``model.advance`` (B segments at once, ``batch.plant``),
and m_k = Q(theta(t_k-d)) (``sensor.py``). The fit is by output error, with multiple shooting:
the fitted part of each recording is cut into segments of SEGMENT_SECONDS, each with its own
initial state, and the defects between a segment's end and the next one's start are residuals
weighted CONTINUITY_WEIGHT (a single free run of the unstable joint drifts). The initial guess
is an equation-error fit on smoothed derivatives, the dead-zone's breakpoints by a grid: started
from the nominal values the output-error fit falls into y'' = -y with the dead-zone swallowing
every steady command. The encoder's resolution is the lattice of the measured angles, the delay
the one whose output-error fit leaves the least residual.

Identifiable: b0 and the dead-zone's slopes enter only as their products, so the fit has
``gain_lower = b0 s_l`` and ``gain_upper = b0 s_r`` and b0 stays nominal (normalized form); the
physical pair's torques all scale with 1 / Ic, so Ic stays nominal, and the lever arm (which the
drive's y^2 curvature determines), k0, the damping and the slopes are fitted (their
linearization, ``MusclePair.linearized``, is reported as the same combinations). The
disturbance's frequency stays nominal.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import savgol_filter
from threadpoolctl import threadpool_limits

from .model import MusclePair, advance
from .parameter_fields import ParameterError, Value, build
from .parameters import NODE_PARAMETERS, build_plant
from .recording import Recording
from .scenarios import Scenario
from .batch.plant import BatchActuator, batch_plant

SEGMENT_SECONDS = 0.5        # multiple shooting: each segment's own initial state
CONTINUITY_WEIGHT = 10.0     # a defect of one floor between segments weighs as 10 samples
VALIDATION_WINDOW = 2.0      # s: the free runs of the validation fit, each from its own state
VALIDATION_STATE = 0.25      # s: the start of a window that gives its initial state
SMOOTHING_SECONDS = 0.05     # Savitzky-Golay window of the equation-error fit's derivatives
MAX_DELAY = 5                # control periods tried
LEVER_ARM_STARTS = (1.0, 0.7, 1.3)   # times the nominal R: the physical fit's starts
DELAY_FLOOR_RATIO = 2.0      # a delay whose fit is within this of the floor needs no other
PROBE_EVALUATIONS = 12       # evaluations of a (delay, start) candidate before the best is solved
DELAY_PROBE_RATIO = 5.0      # a probe within this of the floor is at the delay
MAX_EVALUATIONS = 60         # of a whole fit
SWEEP_COUNT = 100            # draws of the identified uncertainty set
MIN_SECONDS = 2.0            # a recording's fitted part must hold at least this
MIN_CROSSINGS = 2            # times the command must leave the dead-zone's guess on each side
QUANTIZATION_FLOOR = 1.0 / math.sqrt(12.0)   # rms of rounding to a lattice, in resolutions
ENCODER_BITS = range(8, 33)  # a resolution within 1e-9 of 2 pi / 2^n is taken as exactly that
# the identifiable combinations, as the report names them
COMBINATIONS = ('d1', 'd2', 'gain_lower', 'gain_upper', 'deadzone_lower', 'deadzone_upper',
                'disturbance_amplitude')
COMBINATION_TEXT = {'d1': 'd1 (1/s^2)', 'd2': 'd2 (1/s)', 'gain_lower': 'b0 s_l (rad/s^2/V)',
                    'gain_upper': 'b0 s_r (rad/s^2/V)', 'deadzone_lower': 'b1 (V)',
                    'deadzone_upper': 'b2 (V)', 'disturbance_amplitude': 'A_d (rad/s^2)'}


class IdentificationError(ParameterError):
    """Data that cannot determine the model (too short, a command inside the dead-zone)."""


@dataclass(frozen=True)
class Structure:
    """The model form and the nominal plant values that the data cannot replace."""

    model: str                      # 'normalized' or 'physical'
    nominal: Mapping[str, Value]    # a scenario file's plant values

    @property
    def names(self) -> Tuple[str, ...]:
        """The fitted parameters, in the fit's order: the combinations (and the lever arm).

        Fitting the combinations themselves keeps the Jacobian's columns apart; the physical
        pair's lever arm is then left with what only it moves, the drive's y^2 curvature.
        """
        return COMBINATIONS + (('radius',) if self.model == 'physical' else ())

    @property
    def scenario_names(self) -> Tuple[str, ...]:
        """The scenario file's plant parameters that the fit sets."""
        first = ('d1', 'd2') if self.model == 'normalized' else ('radius', 'k0', 'damping')
        return first + ('slope_lower', 'slope_upper', 'deadzone_lower', 'deadzone_upper',
                        'disturbance_amplitude')

    @property
    def fixed(self) -> Tuple[str, ...]:
        """The nominal values the scenario file keeps (what the data cannot separate)."""
        if self.model == 'normalized':
            return ('b0', 'disturbance_frequency', 'input_limit')
        return ('inertia', 'u0', 'kv', 'kf1', 'kf2', 'kf3', 'kf4', 'eps0', 'l0',
                'disturbance_frequency', 'input_limit')

    def _unit_drive(self, radius: float) -> Tuple[float, float]:
        """(b0, d1) of the pair with this lever arm and k0 = 1 (both are linear in k0)."""
        b0, d1, _ = build(MusclePair, {**self.nominal, 'radius': radius, 'k0': 1.0}).linearized()
        return b0, d1

    def plant_values(self, theta: Sequence[float]) -> Dict[str, Value]:
        """The scenario file's plant values of the fitted parameters ``theta``."""
        d1, d2, gl, gr, b1, b2, ad = (float(x) for x in theta[:len(COMBINATIONS)])
        given: Dict[str, Value] = {'deadzone_lower': b1, 'deadzone_upper': b2,
                                   'disturbance_amplitude': ad}
        if self.model == 'normalized':
            b0 = float(self.nominal['b0'])
            given.update(d1=d1, d2=d2)
        else:
            radius = float(theta[-1])
            unit_b0, unit_d1 = self._unit_drive(radius)
            k0 = d1 / unit_d1
            b0 = unit_b0 * k0
            given.update(radius=radius, k0=k0, damping=-d2 * float(self.nominal['inertia']))
        given.update(slope_lower=gl / b0, slope_upper=gr / b0)
        return {**self.nominal, **given}

    def combinations(self, theta: Sequence[float]) -> np.ndarray:
        """What the data determine, COMBINATIONS, at the fitted parameters ``theta``."""
        return np.asarray(theta[:len(COMBINATIONS)], dtype=float)

    def theta_of(self, combinations: Sequence[float]) -> np.ndarray:
        """The fitted parameters from these combinations (the equation-error guess)."""
        extra = [float(self.nominal['radius'])] if self.model == 'physical' else []
        return np.array([float(x) for x in combinations] + extra)

    def starts(self, combinations: Sequence[float]) -> List[np.ndarray]:
        """The fit's starts from the equation-error guess: the lever arm at several values."""
        if self.model == 'normalized':
            return [self.theta_of(combinations)]
        return [np.concatenate([self.theta_of(combinations)[:-1], [factor * float(
            self.nominal['radius'])]]) for factor in LEVER_ARM_STARTS]

    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """The fitted parameters' ranges: the dead-zone's signs, gains of slopes >= 1e-3.

        Physical: k0 > 0 and the damping >= 0 give d1 the sign of the nominal's, d2 <= 0.
        """
        inf = np.inf
        if self.model == 'normalized':
            gain = 1e-3 * float(self.nominal['b0'])
            low, high = [-inf, -inf, gain, gain], [inf] * 4
        else:
            unit_b0, unit_d1 = self._unit_drive(float(self.nominal['radius']))
            gain = 1e-3 * unit_b0 * 1e-6
            d1 = (-inf, -1e-9) if unit_d1 < 0 else (1e-9, inf)
            low, high = [d1[0], -inf, gain, gain], [d1[1], 0.0, inf, inf]
        low += [-1e3, 0.0, -1e3] + ([1e-4] if self.model == 'physical' else [])
        high += [0.0, 1e3, 1e3] + ([10.0] if self.model == 'physical' else [])
        return np.array(low), np.array(high)


@dataclass(frozen=True)
class Segments:
    """The shooting segments of some recordings: commands, times and the angles they predict."""

    command: np.ndarray     # (S, L) u over each segment
    t: np.ndarray           # (S, L)
    measured: np.ndarray    # (S, L) m_{k+d}: the angle each model instant is compared with
    start: np.ndarray       # (S, 2) a first guess of each segment's initial state
    links: np.ndarray       # (C, 2) segment pairs (j, j+1) of one recording: continuity
    delay: int


def cut(recordings: Sequence[Recording], delay: int, length: int,
        smoothed: Sequence[Tuple[np.ndarray, np.ndarray]]) -> Segments:
    """Segments of ``length`` instants over each recording, aligned for a delay of ``delay``."""
    command, times, measured, start, links = [], [], [], [], []
    for rec, (y, dy) in zip(recordings, smoothed):
        count = (len(rec.t) - delay) // length
        first = len(command)
        for j in range(count):
            k = j * length
            command.append(rec.command[k:k + length])
            times.append(rec.t[k:k + length])
            measured.append(rec.position[k + delay:k + delay + length])
            start.append((y[k + delay], dy[k + delay]))
            if j:
                links.append((first + j - 1, first + j))
    return Segments(np.array(command), np.array(times), np.array(measured), np.array(start),
                    np.array(links, dtype=int).reshape(-1, 2), delay)


def shoot(structure: Structure, thetas: Sequence[np.ndarray], states: np.ndarray,
          segments: Segments) -> Tuple[np.ndarray, np.ndarray]:
    """Each parameter set from each segment's state: predicted angles (K, S, L), ends (K, S, 2).

    ``states`` is (K, S, 2); the K x S runs go through ``model.advance`` as one batch.
    """
    count, length = segments.command.shape
    setups = [build_plant(structure.plant_values(theta)) for theta in thetas]
    plant = batch_plant([s.plant for s in setups for _ in range(count)])
    actuator = BatchActuator([s.actuator for s in setups for _ in range(count)])
    runs = len(setups) * count
    v = actuator.output(np.tile(segments.command, (len(setups), 1)).T)      # (L, B)
    t = np.tile(segments.t, (len(setups), 1)).T
    dt = float(np.median(np.diff(segments.t[0])))
    step = setups[0].integration_step
    y1, y2 = states[..., 0].reshape(runs), states[..., 1].reshape(runs)
    predicted = np.empty((length, runs))
    with np.errstate(over='ignore', invalid='ignore'):
        for i in range(length):
            predicted[i] = y1
            y1, y2 = advance(plant, (y1, y2), v[i], t[i], dt, step)
    shape = (len(setups), count)
    return predicted.T.reshape(shape + (length,)), np.stack([y1, y2], -1).reshape(shape + (2,))


@dataclass
class Problem:
    """The multiple-shooting least squares: z = (theta if fitted, the segments' states)."""

    structure: Structure
    segments: Segments
    floor: float                      # rad: what one residual unit is
    theta: Optional[np.ndarray]       # fixed parameters; None: fitted
    continuity: bool = True
    cache: Dict[bytes, np.ndarray] = field(default_factory=dict)

    @property
    def free(self) -> int:
        return 0 if self.theta is not None else len(self.structure.names)

    @property
    def span(self) -> float:
        return float(self.segments.t[0, -1] - self.segments.t[0, 0])

    def split(self, z: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        theta = self.theta if self.theta is not None else z[:self.free]
        return theta, z[self.free:].reshape(-1, 2)

    def _residuals(self, predicted: np.ndarray, ends: np.ndarray,
                   states: np.ndarray) -> np.ndarray:
        parts = [((predicted - self.segments.measured) / self.floor).ravel()]
        if self.continuity and len(self.segments.links):
            j, k = self.segments.links.T
            defect = states[k] - ends[j]
            parts.append(CONTINUITY_WEIGHT * (defect / [self.floor, self.floor / self.span])
                         .ravel())
        return np.concatenate(parts)

    def residuals(self, z: np.ndarray) -> np.ndarray:
        key = z.tobytes()
        if key not in self.cache:
            theta, states = self.split(z)
            predicted, ends = shoot(self.structure, [theta], states[None], self.segments)
            self.cache = {key: self._residuals(predicted[0], ends[0], states)}
        return self.cache[key]

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        """The Jacobian by forward differences, every perturbation in one batch.

        Each parameter, then every segment's y1 at once and every y2 at once: a segment's state
        moves only its own segment and the defects next to it.
        """
        theta, states = self.split(z)
        steps = 1e-6 * np.maximum(np.abs(theta), 1.0)
        _, high = self.structure.bounds()
        steps = np.where(theta + steps > high, -steps, steps)
        state_steps = (self.floor, self.floor / self.span)
        thetas = [theta] + [theta + steps[p] * np.eye(len(theta))[p] for p in range(self.free)]
        thetas += [theta, theta]
        sets = np.repeat(states[None], len(thetas), 0)
        sets[-2, :, 0] += state_steps[0]
        sets[-1, :, 1] += state_steps[1]
        predicted, ends = shoot(self.structure, thetas, sets, self.segments)
        base = self._residuals(predicted[0], ends[0], states)
        self.cache = {z.tobytes(): base}
        count, length = self.segments.command.shape
        jac = np.zeros((base.size, z.size))
        for p in range(self.free):
            jac[:, p] = (self._residuals(predicted[1 + p], ends[1 + p], states) - base) / steps[p]
        rows = np.arange(count * length).reshape(count, length)
        links = self.segments.links
        defects = count * length + 2 * np.arange(len(links)) if self.continuity else ()
        for c in range(2):
            h = state_steps[c]
            d_pred = (predicted[-2 + c] - predicted[0]) / (h * self.floor)      # (S, L)
            d_end = (ends[-2 + c] - ends[0]) / h                                   # (S, 2)
            columns = self.free + 2 * np.arange(count) + c
            jac[rows, columns[:, None]] = d_pred
            if self.continuity and len(links):
                scale = CONTINUITY_WEIGHT / np.array([self.floor, self.floor / self.span])
                j, k = links.T
                for r in range(2):
                    jac[defects + r, columns[k]] = scale[r] * (r == c)
                    jac[defects + r, columns[j]] = -scale[r] * d_end[j, r]
        return jac

    def solve(self, z0: np.ndarray, evaluations: int = MAX_EVALUATIONS):
        """``least_squares`` from z0 for at most ``evaluations`` residual evaluations."""
        low, high = self.structure.bounds()
        n = z0.size - self.free
        bounds = (np.concatenate([low[:self.free], np.full(n, -np.inf)]),
                  np.concatenate([high[:self.free], np.full(n, np.inf)]))
        z0 = np.clip(z0, bounds[0], bounds[1])
        with threadpool_limits(1):   # the SVD of J is small: BLAS threads only contend for cores
            return least_squares(self.residuals, z0, jac=self.jacobian, bounds=bounds,
                                 x_scale='jac', method='trf', max_nfev=evaluations, xtol=1e-10,
                                 ftol=1e-10)

    def position_residual(self, solution) -> float:
        """The rms angle error (rad) of a solution, the defects left out."""
        count, span = self.segments.command.shape
        return float(np.sqrt(np.mean((solution.fun[:count * span] * self.floor) ** 2)))


def resolution_of(positions: np.ndarray) -> float:
    """The encoder's resolution: the lattice the measured angles lie on; 0 if none is found.

    The smallest step between distinct angles, refined over every step as a whole number of it,
    and taken as 2 pi / 2^n when it is that within 1e-9.
    """
    values = np.unique(positions)
    steps = np.diff(values)
    steps = steps[steps > 1e-12]
    if not steps.size:
        return 0.0
    guess = float(steps.min())
    counts = np.round(steps / guess)
    if np.max(np.abs(steps / guess - counts)) > 1e-3:
        return 0.0
    resolution = float(np.sum(steps) / np.sum(counts))
    for bits in ENCODER_BITS:
        exact = 2.0 * math.pi / 2**bits
        if abs(resolution / exact - 1.0) < 1e-9:
            return exact
    return resolution


def smoothed(rec: Recording, delay: int = 0) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Savitzky-Golay estimates of theta, theta', theta'' at each t_k, read ``delay`` later."""
    dt = rec.period
    window = 2 * int(round(SMOOTHING_SECONDS / dt / 2)) + 1
    m = np.concatenate([rec.position[delay:], np.full(delay, rec.position[-1])])
    return tuple(savgol_filter(m, window, 3, deriv=k, delta=dt, mode='interp')
                 for k in range(3))


def equation_error(recordings: Sequence[Recording], frequency: float
                   ) -> Dict[int, Tuple[np.ndarray, float]]:
    """The combinations by least squares of theta'' on the model's regressors, per delay.

    theta'' = d1 theta + d2 theta' + b0 s_l min(u - b1, 0) + b0 s_r max(u - b2, 0)
    + A_d sin(theta + theta') cos(w_d t), the commands' terms smoothed as the angle is, is linear
    but in b1, b2: those by a grid, coarse then fine, at delay 0; then each delay up to MAX_DELAY
    with them. Returns per delay the combinations and the rms equation error.
    """
    window = 2 * int(round(SMOOTHING_SECONDS / recordings[0].period / 2)) + 1
    u = np.concatenate([rec.command for rec in recordings])
    t = np.concatenate([rec.t for rec in recordings])
    every = slice(None, None, 5)     # neighbours of a smoothed sample add little

    def smooth(x: np.ndarray) -> np.ndarray:
        parts, first = [], 0
        for rec in recordings:
            parts.append(savgol_filter(x[first:first + len(rec.t)], window, 3, mode='interp'))
            first += len(rec.t)
        return np.concatenate(parts)[every]

    lower: Dict[float, np.ndarray] = {}
    upper: Dict[float, np.ndarray] = {}

    def fit(states: Tuple[np.ndarray, ...], b1: float, b2: float) -> Tuple[float, np.ndarray]:
        if b1 not in lower:
            lower[b1] = smooth(np.minimum(u - b1, 0.0))
        if b2 not in upper:
            upper[b2] = smooth(np.maximum(u - b2, 0.0))
        y, dy, ddy, wave = states
        a = np.stack([y, dy, lower[b1], upper[b2], wave], 1)
        coef, *_ = np.linalg.lstsq(a, ddy, rcond=None)
        return float(np.mean((a @ coef - ddy) ** 2)), coef

    def states_at(delay: int) -> Tuple[np.ndarray, ...]:
        y, dy, ddy = (np.concatenate(x)[every] for x in
                      zip(*(smoothed(rec, delay) for rec in recordings)))
        return y, dy, ddy, smooth(np.sin(np.concatenate(
            [np.sum(smoothed(rec, delay)[:2], 0) for rec in recordings])) * np.cos(frequency * t))

    at_zero = states_at(0)
    lowest, highest = max(float(u.min()), -20.0), min(float(u.max()), 20.0)
    best = (math.inf, 0.0, 0.0)
    for step, span in ((0.5, None), (0.05, 0.5)):
        if span is None:
            lowers = np.arange(min(lowest, 0.0), 1e-9, step)
            uppers = np.arange(0.0, max(highest, 0.0) + 1e-9, step)
        else:
            lowers = np.clip(np.arange(best[1] - span, best[1] + span + 1e-9, step), None, 0.0)
            uppers = np.clip(np.arange(best[2] - span, best[2] + span + 1e-9, step), 0.0, None)
        for b1 in np.unique(np.round(lowers, 6)):
            for b2 in np.unique(np.round(uppers, 6)):
                cost = fit(at_zero, float(b1), float(b2))[0]
                if cost < best[0]:
                    best = (cost, float(b1), float(b2))
    _, b1, b2 = best
    guesses = {}
    for delay in range(MAX_DELAY + 1):
        cost, (d1, d2, gl, gr, ad) = fit(states_at(delay), b1, b2)
        guesses[delay] = (np.array([d1, d2, gl, gr, b1, b2, ad]), math.sqrt(cost))
    return guesses


def check_excitation(recordings: Sequence[Recording], combinations: np.ndarray) -> None:
    """IdentificationError unless the commands leave the dead-zone often on both sides."""
    b1, b2 = combinations[4], combinations[5]
    for rec in recordings:
        below, above = rec.command < b1, rec.command > b2
        for name, side in (('below b1', below), ('above b2', above)):
            entries = int(np.sum(side[1:] & ~side[:-1])) + int(side[0])
            if entries < MIN_CROSSINGS:
                raise IdentificationError(
                    f'{rec.name}: the command leaves the dead-zone {name} {entries} times '
                    f'(b1 ~ {b1:.2f} V, b2 ~ {b2:.2f} V): at least {MIN_CROSSINGS} are needed '
                    'to determine the breakpoints and the gains b0 s_l, b0 s_r')


@dataclass
class Fit:
    """An identification: the estimates, their 95 % intervals, the residual against the floor."""

    structure: Structure
    theta: np.ndarray
    theta_std: np.ndarray
    scenario_std: Dict[str, float]   # of the scenario file's fitted values (delta method)
    resolution: float
    delay: int
    period: float
    residual: float                  # rad rms, position residuals of the fitted segments
    floor: float                     # rad rms: the quantization's, 0 without a lattice
    equation_error: np.ndarray       # the initial guess's combinations
    delay_costs: Dict[int, float]    # residual rms per delay tried
    seconds: float
    segments: int
    velocity_measured: bool
    states: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 2)))

    @property
    def combinations(self) -> np.ndarray:
        return self.structure.combinations(self.theta)

    @property
    def combination_std(self) -> np.ndarray:
        return self.theta_std[:len(COMBINATIONS)]

    @property
    def residual_ratio(self) -> float:
        return self.residual / self.floor if self.floor > 0 else math.nan

    def at_floor(self, ratio: float) -> bool:
        """Whether the residual is within ``ratio`` of the floor (without a lattice: unknown)."""
        return not self.floor > 0 or self.residual_ratio <= ratio

    def scenario_values(self) -> Dict[str, Value]:
        """The plant values of the identified scenario file: the fit, the sensor, the nominal."""
        values = self.structure.plant_values(self.theta)
        values.update(position_resolution=self.resolution, measurement_delay=self.delay,
                      velocity_measured=self.velocity_measured)
        return values


def floor_of(resolution: float, positions: np.ndarray) -> float:
    """One residual unit: the quantization's rms, or 1e-6 of the angles' spread without one."""
    return resolution * QUANTIZATION_FLOOR if resolution > 0 else \
        1e-6 * max(float(np.ptp(positions)), 1.0)


def _search(structure: Structure, recordings: Sequence[Recording],
            guesses: Dict[int, Tuple[np.ndarray, float]], first: int, floor: float,
            length: int, enough: float) -> Tuple[object, Problem, Dict[int, float]]:
    """The output-error fit over the delays next to ``first`` and the starts, cheapest first.

    Each candidate (a delay, a start) runs PROBE_EVALUATIONS evaluations. The first start at
    each delay in turn until one comes within DELAY_PROBE_RATIO floors (the equation-error
    delay is one period off on some joints: 7.5 to 10 floors there, 1.0 at the true one); then,
    unless within ``enough``, the other starts at each delay probed (the physical lever arm can
    stop in a minimum of the curvature: 3.2 floors from the nominal R on a joint, 1.0 from
    1.3 R): at the equation-error delay first, then the others the least residual first. From a
    lever arm that far off a delay's residual does not say which delay is right: on a joint the
    nominal R left 18.7 floors at the true delay, the equation-error one, and 8.4 one period
    off. The best candidate is then solved to the end.
    """
    delays = [d for d in (first, first - 1, first + 1) if 0 <= d <= MAX_DELAY]
    problems: Dict[int, Problem] = {}
    probes: List[Tuple[float, int, object]] = []

    def probe(delay: int, theta0: np.ndarray) -> float:
        if delay not in problems:
            smooth = [smoothed(rec, delay)[:2] for rec in recordings]
            problems[delay] = Problem(structure, cut(recordings, delay, length, smooth), floor,
                                      None)
        problem = problems[delay]
        solution = problem.solve(np.concatenate([theta0, problem.segments.start.ravel()]),
                                 PROBE_EVALUATIONS)
        probes.append((problem.position_residual(solution), delay, solution))
        return probes[-1][0]

    for delay in delays:
        if probe(delay, structure.starts(guesses[delay][0])[0]) <= DELAY_PROBE_RATIO * floor:
            break
    best = min(p[0] for p in probes)
    for _, delay, _ in sorted(probes, key=lambda p: (p[1] != first, p[0])):
        for theta0 in structure.starts(guesses[delay][0])[1:]:
            if best <= enough:
                break
            best = min(best, probe(delay, theta0))
    _, delay, solution = min(probes, key=lambda p: p[0])
    problem = problems[delay]
    if solution.status == 0:                 # stopped by PROBE_EVALUATIONS: go on from there
        solution = problem.solve(solution.x)
    costs = {d: min(r for r, e, _ in probes if e == d) for d in problems}
    costs[delay] = problem.position_residual(solution)
    return solution, problem, costs


def identify(structure: Structure, recordings: Sequence[Recording]) -> Fit:
    """Fit ``structure`` to the recordings (their whole length: split off validation first)."""
    started = time.perf_counter()
    period = recordings[0].period
    length = int(round(SEGMENT_SECONDS / period))
    for rec in recordings:
        if len(rec.t) * rec.period < MIN_SECONDS or len(rec.t) < 2 * length:
            raise IdentificationError(
                f'{rec.name}: {len(rec.t) * rec.period:.2f} s to fit: at least '
                f'{max(MIN_SECONDS, 2 * SEGMENT_SECONDS):g} s are needed')
    positions = np.concatenate([rec.position for rec in recordings])
    resolution = resolution_of(positions)
    floor = floor_of(resolution, positions)
    frequency = float(structure.nominal['disturbance_frequency'])
    guesses = equation_error(recordings, frequency)
    first = min(guesses, key=lambda d: guesses[d][1])
    check_excitation(recordings, guesses[first][0])
    enough = DELAY_FLOOR_RATIO * floor * (resolution > 0)
    solution, problem, costs = _search(structure, recordings, guesses, first, floor, length,
                                       enough)
    delay = problem.segments.delay
    residual = costs[delay]
    theta, states = problem.split(solution.x)
    jac = solution.jac
    dof = max(jac.shape[0] - jac.shape[1], 1)
    variance = 2.0 * solution.cost / dof
    covariance = variance * np.linalg.pinv(jac.T @ jac)[:problem.free, :problem.free]
    gradient = _scenario_gradient(structure, theta)
    scenario_std = dict(zip(structure.scenario_names,
                            np.sqrt(np.diag(gradient @ covariance @ gradient.T)).tolist()))
    return Fit(structure, theta, np.sqrt(np.diag(covariance)), scenario_std, resolution,
               delay, period, residual,
               resolution * QUANTIZATION_FLOOR, guesses[delay][0], costs,
               time.perf_counter() - started, problem.segments.command.shape[0],
               all(rec.velocity_measured for rec in recordings), states)


def _scenario_gradient(structure: Structure, theta: np.ndarray) -> np.ndarray:
    """d(the scenario file's fitted values) / d theta, by forward differences."""
    def values(x: np.ndarray) -> np.ndarray:
        plant = structure.plant_values(x)
        return np.array([float(plant[name]) for name in structure.scenario_names])
    base = values(theta)
    gradient = np.zeros((base.size, theta.size))
    for p in range(theta.size):
        h = 1e-7 * max(abs(theta[p]), 1e-3)
        shifted = theta.copy()
        shifted[p] += h
        gradient[:, p] = (values(shifted) - base) / h
    return gradient


@dataclass(frozen=True)
class Validation:
    """Free runs of VALIDATION_WINDOW from fitted initial states: compare's fit and the traces."""

    fit_percent: float
    residual: float
    t: np.ndarray
    measured: np.ndarray
    simulated: np.ndarray


def validate(fit: Fit, recording: Recording) -> Validation:
    """The model's free runs over windows of ``recording``, each from its estimated initial state.

    The parameters are the fit's; only each window's initial state is estimated, from the
    window's first VALIDATION_STATE s (an unstable joint's single free run drifts from any
    estimated state; shooting over the whole window each iteration cost 8x the time).
    fit = 100 (1 - ||y - y_hat|| / ||y - mean y||).
    """
    length = int(round(VALIDATION_WINDOW / fit.period))
    if len(recording.t) - fit.delay < length:
        length = len(recording.t) - fit.delay
    segments = cut([recording], fit.delay, length, [smoothed(recording, fit.delay)[:2]])
    floor = fit.floor if fit.floor > 0 else floor_of(0.0, recording.position)
    head = min(length, int(round(VALIDATION_STATE / fit.period)))
    starts = dataclasses.replace(segments, command=segments.command[:, :head],
                                 t=segments.t[:, :head], measured=segments.measured[:, :head])
    problem = Problem(fit.structure, starts, floor, fit.theta, continuity=False)
    solution = problem.solve(segments.start.ravel())
    _, states = problem.split(solution.x)
    return compare(fit, states, segments)


def fitted_trace(fit: Fit, recordings: Sequence[Recording]) -> Validation:
    """The fitted segments' prediction against the measured angle (the figure's left part)."""
    smooth = [smoothed(rec, fit.delay)[:2] for rec in recordings]
    segments = cut(recordings, fit.delay, int(round(SEGMENT_SECONDS / fit.period)), smooth)
    return compare(fit, fit.states, segments)


def compare(fit: Fit, states: np.ndarray, segments: Segments) -> Validation:
    """The fit's runs from ``states`` over ``segments`` against the measured angle."""
    predicted, _ = shoot(fit.structure, [fit.theta], states[None], segments)
    measured, simulated = segments.measured.ravel(), predicted[0].ravel()
    error = measured - simulated
    percent = 100.0 * (1.0 - np.linalg.norm(error) / np.linalg.norm(measured - measured.mean()))
    return Validation(float(percent), float(np.sqrt(np.mean(error ** 2))), segments.t.ravel(),
                      measured, simulated)


def describe_fixed(structure: Structure) -> List[str]:
    """``name = value`` of each nominal value the identified scenario keeps."""
    return [f'{name} = {structure.nominal[name]!r}' for name in structure.fixed]


def scenario_document(fit: Fit, nominal: Scenario) -> Dict[str, object]:
    """The identified scenario file: ``nominal``'s with the fit's plant values, as a document.

    The fitted parameters and the sensor's resolution, delay and velocity sensor are the fit's;
    the rest of the plant and the whole controller are ``nominal``'s.
    """
    rate = nominal.plant['control_rate']
    plant = {k: v for k, v in fit.scenario_values().items() if k != 'control_rate'}
    controller = {k: v for k, v in nominal.controller.items() if k != 'control_rate'}
    return {'/**': {'ros__parameters': {'control_rate': rate}},
            'plant': {'ros__parameters': plant},
            'controller': {'ros__parameters': controller}}


def sweep_document(fit: Fit, scenario_file: Path, count: int = SWEEP_COUNT,
                   bars: Optional[Mapping[str, float]] = None) -> Dict[str, object]:
    """An uncertainty set over the identified scenario, as a document.

    Each fitted parameter uniform over its 95 % interval (within its allowed range), under the
    scenario file's own controller; with ``bars`` (what ``tune`` needs) a run's bounds.
    """
    specs = {s.name: s for s in NODE_PARAMETERS['plant']}
    values = fit.structure.plant_values(fit.theta)
    parameters: Dict[str, object] = {}
    for name, std in fit.scenario_std.items():
        value = float(values[name])
        low = float(max(value - 1.96 * std, specs[name].low))
        high = float(min(value + 1.96 * std, specs[name].high))
        if low < high:
            parameters[name] = {'uniform': [low, high]}
    return {'scenario': str(scenario_file), 'controller': 'file', 'count': count, 'seed': 1,
            'duration': 20.0, **({'bars': dict(bars)} if bars else {}),
            'parameters': parameters}
