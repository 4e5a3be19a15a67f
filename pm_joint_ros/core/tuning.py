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

"""A tune file, and how a candidate's gains are scored on an uncertainty set and certified.

    sweep: ../sweeps/real_actuator.yaml  # the set (scenario, controller, seed, bars), from here
    controller: adaptive_inverse:inverse_valve  # instead of the set's controller (optional)
    gains:                                     # searched, in the sweep file's distribution syntax
      alpha: {log_uniform: [0.5, 5.0]}
      k: {uniform: [4.0, 24.0]}
    trials: 200          # candidates scored
    draws: 64            # runs 0 .. draws - 1 of the set per candidate, the same for all
    certify: 300         # fresh runs for the best candidate (the set drawn from certify_seed)
    certify_seed: 1001   # default: the set's seed + 1000
    objective: cvar_0.9  # or pass_rate
    population: 8        # candidates per generation, scored as one batch (default: CMA-ES's)
    seed: 1              # the search's

A run's excess is the largest of its metrics over their bars (``sweep_runs``: a run passes iff
its excess is at most 1), capped at ``EXCESS_CAP`` (a diverged run counts as the cap), so that
the objective stays finite. ``cvar_A`` is the mean excess of the worst (1 - A) of the draws: the
tail the pass rate is decided in, but graded where the pass rate is flat. docs/tuning.md.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .parameter_fields import ParameterError, Value
from .parameters import NODE_PARAMETERS
from .scenarios import check_entries, read_yaml
from .study_runs import CONTROLLERS
from .sweep_runs import Row, RunOf, excess, failed
from .uncertainty import Distribution, UncertaintySet, distribution, load_uncertainty_set

KEYS = ('sweep', 'controller', 'gains', 'trials', 'draws', 'certify', 'certify_seed',
        'objective', 'population', 'seed')
SEARCHED_KINDS = ('uniform', 'log_uniform')
EXCESS_CAP = 100.0          # a run's excess counts at most this (a diverged run: this)
CERTIFY_SEED_OFFSET = 1000  # the default certification seed: the set's seed + this
CONFIDENCE = 0.95           # of the failure-probability bound


@dataclass(frozen=True)
class Objective:
    """What a candidate's draws are reduced to, smaller is better: ``cvar_A`` or ``pass_rate``."""

    name: str

    @property
    def level(self) -> Optional[float]:
        return float(self.name.split('_', 1)[1]) if self.name.startswith('cvar_') else None

    def loss(self, excesses: Sequence[float]) -> float:
        """The loss of one candidate's excesses (one per draw)."""
        if self.level is None:
            return fail_fraction(excesses)
        return cvar(excesses, self.level)


def parse_objective(given: Any) -> Objective:
    """``pass_rate`` or ``cvar_A`` with 0 <= A < 1; ParameterError otherwise."""
    if given == 'pass_rate':
        return Objective(given)
    if isinstance(given, str) and given.startswith('cvar_'):
        try:
            level = float(given[5:])
        except ValueError:
            level = math.nan
        if 0.0 <= level < 1.0:
            return Objective(given)
    raise ParameterError(f"'objective' = {given!r}: expected pass_rate or cvar_A with "
                         '0 <= A < 1 (e.g. cvar_0.9)')


def capped_excess(r: Row, bars: Dict[str, float]) -> float:
    """A run's excess over its bars, at most EXCESS_CAP (a diverged run: EXCESS_CAP)."""
    return min(excess(r, bars), EXCESS_CAP)


def fail_fraction(excesses: Sequence[float]) -> float:
    """The fraction of runs outside their bars (1 - the pass rate)."""
    return float(np.mean(np.asarray(excesses) > 1.0))


def cvar(excesses: Sequence[float], level: float) -> float:
    """The mean of the worst ``ceil((1 - level) n)`` excesses (at least one)."""
    worst = np.sort(np.asarray(excesses, dtype=float))[::-1]
    return float(np.mean(worst[:max(1, math.ceil((1.0 - level) * len(worst) - 1e-9))]))


def failure_bound(failures: int, runs: int, confidence: float = CONFIDENCE) -> float:
    """Clopper-Pearson upper bound of the failure probability after ``failures`` in ``runs``.

    With no failure in n runs it is 1 - (1 - confidence)^(1/n): 0.99 % for 300 runs at 95 %.
    """
    from scipy.stats import beta
    if failures >= runs:
        return 1.0
    return float(beta.ppf(confidence, failures + 1, runs - failures))


@dataclass(frozen=True)
class TuneSettings:
    """A checked tune file."""

    path: Path
    uset: UncertaintySet
    gains: Tuple[Distribution, ...]
    trials: int
    draws: int
    certify: int
    certify_seed: int
    objective: Objective
    population: Optional[int]
    seed: int

    def runs(self, candidates: Sequence[Dict[str, Value]]) -> List[RunOf]:
        """The runs that score ``candidates``: each candidate's gains over draws 0 .. draws-1."""
        return [(self.uset.with_fixed(gains), draw) for gains in candidates
                for draw in range(self.draws)]

    def certification_set(self, gains: Dict[str, Value]) -> UncertaintySet:
        """The set with ``gains`` in every run, drawn from the certification seed."""
        return self.uset.with_seed(self.certify_seed).with_fixed(gains)

    def score(self, rows: Sequence[Row]) -> Dict[str, float]:
        """One candidate's loss, pass rate and cvar_0.9 from its rows (one per draw)."""
        excesses = [capped_excess(r, self.uset.bars) for r in rows]
        return {'loss': self.objective.loss(excesses),
                'pass_rate': sum(not failed(r, self.uset.bars) for r in rows) / len(rows),
                'cvar_0.9': cvar(excesses, 0.9)}


def _integer(document: Dict[str, Any], key: str, default: Optional[int], low: int) -> int:
    value = document.get(key, default)
    if value is None:
        raise ParameterError(f"no '{key}' entry: expected an int >= {low}")
    if not isinstance(value, int) or isinstance(value, bool) or value < low:
        raise ParameterError(f"'{key}' = {value!r}: expected an int >= {low}")
    return value


def _gain(name: str, given: Any, uset: UncertaintySet) -> Distribution:
    controller = {s.name for s in NODE_PARAMETERS['controller']}
    if name not in controller:
        raise ParameterError(f"gains: '{name}' is not a controller parameter: expected one of "
                             + ', '.join(sorted(controller)))
    if name in uset.names:
        raise ParameterError(f"gains: '{name}' is drawn by the sweep file: tune another gain")
    if not (isinstance(given, dict) and len(given) == 1 and next(iter(given)) in
            SEARCHED_KINDS):
        raise ParameterError(f"gains: '{name}' = {given!r}: expected one mapping "
                             f"{{KIND: [low, high]}} with KIND one of {', '.join(SEARCHED_KINDS)}")
    try:
        return distribution(name, given, uset.scenario)
    except ParameterError as err:
        raise ParameterError(f'gains: {err}') from None


def load_tune_file(path: Union[str, Path]) -> TuneSettings:
    """Read and check a tune file; every error is ParameterError naming the file and entry."""
    path = Path(path)
    document = read_yaml(path, 'tune file')
    try:
        check_entries(document, KEYS)
        if not isinstance(document.get('sweep'), str):
            raise ParameterError("'sweep' = {!r}: expected the path of a sweep file".format(
                document.get('sweep')))
        given_gains = document.get('gains')
        if not isinstance(given_gains, dict) or not given_gains:
            raise ParameterError(f"'gains' = {given_gains!r}: expected a mapping of at least "
                                 'one controller parameter to its range')
        trials = _integer(document, 'trials', None, 1)
        draws = _integer(document, 'draws', None, 1)
        certify = _integer(document, 'certify', 300, 1)
        population = document.get('population')
        if population is not None:
            population = _integer(document, 'population', None, 2)
        seed = _integer(document, 'seed', 0, 0)
        objective = parse_objective(document.get('objective', 'cvar_0.9'))
        sweep_path = Path(document['sweep'])
        if (path.parent / sweep_path).exists():      # relative to the tune file, else as given
            sweep_path = path.parent / sweep_path
    except ParameterError as err:
        raise ParameterError(f'{path}: {err}') from None
    uset = load_uncertainty_set(sweep_path)
    try:
        controller = document.get('controller', uset.controller)
        if controller not in CONTROLLERS:
            raise ParameterError(f"'controller' = {controller!r}: expected one of "
                                 + ', '.join(CONTROLLERS))
        uset = dataclasses.replace(uset, controller=controller)
        for key, runs in (('draws', draws), ('certify', certify)):
            if runs > uset.runs:
                raise ParameterError(f"'{key}' = {runs}: the sweep file {sweep_path} has "
                                     f'{uset.runs} runs (count)')
        certify_seed = _integer(document, 'certify_seed', uset.seed + CERTIFY_SEED_OFFSET, 0)
        if certify_seed == uset.seed:
            raise ParameterError(f"'certify_seed' = {certify_seed} is the seed the gains are "
                                 'tuned on: expected fresh draws, another seed')
        gains = tuple(_gain(str(name), given, uset) for name, given in given_gains.items())
    except ParameterError as err:
        raise ParameterError(f'{path}: {err}') from None
    return TuneSettings(path, uset, gains, trials, draws, certify, certify_seed, objective,
                        population, seed)
