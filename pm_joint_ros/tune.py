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

"""Tune (no ROS): gains that hold across an uncertainty set, searched by CMA-ES, certified.

    tune TUNE.yaml [--out DIR] [--workers N] [--scheduler ADDR] [--resume] [--no-figures]

The tune file (``core/tuning.py``, docs/tuning.md) names a sweep file (the uncertainty set, its
controller and bars) and may name another controller to start from (a preset), the gains searched
and their ranges, the trials, the draws each candidate is scored on (the same for all: common
random numbers), and the fresh draws of the certification.
Trial 0 is the controller's own gains (the baseline); then Optuna's CMA-ES sampler proposes a
generation of candidates at a time, from the centre of the ranges; a generation's candidates x
draws run as batches of the sweep's core on Dask (a LocalCluster, ``--scheduler`` for a cluster,
``--workers 0`` in this process). The study lives in DIR/study.db (SQLite; ``optuna-dashboard
sqlite:///DIR/study.db`` shows it): a tune killed at any moment loses no finished trial, and
``--resume`` scores the trials it left unfinished (a trial caught while its gains were being
written is marked FAIL instead), then goes on.

Writes to DIR ``best.yaml`` (the scenario file with the best gains), ``trials.csv``,
``summary.json`` (best gains, the objective per trial, the certification: pass rate on the fresh
draws and the failure probability it bounds at 95 % confidence), ``objective.png`` and the
certification's ``certification/histograms.png`` and ``rows.jsonl``.
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import json
import logging
import math
import os
import sys
import time
import warnings
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

import yaml

from .core.parameters import ParameterError, Value
from .core.scenarios import read_parameter_file
from .core.study_runs import controller_values
from .core.sweep_runs import (RunOf, Row, chunk_size, chunks, dask_client, rows_of,
                              summarize)
from .core.tuning import TuneSettings, failure_bound, load_tune_file
from .core.uncertainty import BAR_METRICS

STUDY = 'study.db'
STUDY_NAME = 'tune'
TRIAL_KEYS = ('loss', 'pass_rate', 'cvar_0.9')


def distributions(settings: TuneSettings) -> Dict[str, Any]:
    """Optuna's distribution of each searched gain."""
    from optuna.distributions import FloatDistribution
    return {d.name: FloatDistribution(d.values[0], d.values[1], log=d.kind == 'log_uniform')
            for d in settings.gains}


def baseline_gains(settings: TuneSettings) -> Dict[str, float]:
    """The controller's own values of the searched gains: trial 0, even outside the ranges.

    A log_uniform gain whose own value is 0 or less (which it cannot take) starts at its low end.
    """
    values = controller_values(settings.uset.scenario, settings.uset.controller)
    return {d.name: float(values[d.name]) if d.kind != 'log_uniform' or values[d.name] > 0
            else d.values[0] for d in settings.gains}


def population(settings: TuneSettings) -> int:
    """Candidates per generation: the tune file's, else CMA-ES's default for the dimension."""
    if settings.population is not None:
        return settings.population
    import cmaes
    import numpy as np
    return cmaes.CMA(mean=np.zeros(len(settings.gains)), sigma=1.0).population_size


class Scorer:
    """Runs candidates' draws as batches on a Dask client or in this process."""

    def __init__(self, client: Any = None) -> None:
        self.client = client

    def rows(self, runs: Sequence[RunOf]) -> List[Row]:
        """The rows of ``runs`` in order: one chunk per worker, as few batches as memory allows.

        The chunk size is the sweep's ``chunk_size`` for the first run's set (all of a tune's
        runs are of one scenario, so of one size).
        """
        workers = 1 if self.client is None else \
            max(1, sum(self.client.nthreads().values()))
        size = chunk_size(runs[0][0], len(runs), workers)
        parts = chunks(runs, size)
        if self.client is None:
            return [r for part in parts for r in rows_of(part)]
        futures = self.client.map(rows_of, parts, pure=False)
        return [r for part in self.client.gather(futures) for r in part]

    def scores(self, settings: TuneSettings, candidates: Sequence[Dict[str, Value]]
               ) -> List[Dict[str, float]]:
        """Each candidate's score (``TuneSettings.score``) over the tune's draws."""
        rows = self.rows(settings.runs(candidates))
        n = settings.draws
        return [settings.score(rows[k * n:(k + 1) * n]) for k in range(len(candidates))]


class Progress:
    """Trials done of total, the best so far and the time left, a line on stderr."""

    def __init__(self, total: int, done: int) -> None:
        self.total, self.first = total, done
        self.started = time.perf_counter()

    def line(self, done: int, best: Any, objective: str) -> str:
        elapsed = time.perf_counter() - self.started
        new = done - self.first
        left = (self.total - done) * elapsed / new if new > 0 else math.inf
        left_text = f'{left / 60:.1f} min left' if math.isfinite(left) else 'time left unknown'
        return (f'tune: {done}/{self.total} trials, best {objective} {best.value:.4g} '
                f"(pass rate {100 * best.user_attrs['pass_rate']:.1f} %) at trial "
                f'{best.number}, {left_text}')


def open_study(settings: TuneSettings, out: Path, resume: bool):
    """The study in DIR/study.db: created, or loaded with ``resume`` (same tune file only)."""
    import optuna
    optuna.logging.set_verbosity(logging.WARNING)
    # trial 0 is the controller's own gains, which may lie outside the ranges searched
    warnings.filterwarnings('ignore', message='Fixed parameter .* is out of range')
    path = out / STUDY
    if path.exists() != resume:
        raise ParameterError(f'{path} exists: --resume continues it, or choose another --out'
                             if path.exists() else
                             f'{path}: no tune to resume (run without --resume)')
    out.mkdir(parents=True, exist_ok=True)
    sampler = optuna.samplers.CmaEsSampler(seed=settings.seed, popsize=population(settings),
                                           warn_independent_sampling=False)
    study = optuna.create_study(storage=f'sqlite:///{path}', study_name=STUDY_NAME,
                                sampler=sampler, direction='minimize', load_if_exists=resume)
    text = settings.path.read_text()
    if not resume:
        study.set_user_attr('tune_file', text)
        study.enqueue_trial(baseline_gains(settings), user_attrs={'baseline': True})
    elif study.user_attrs.get('tune_file') != text:
        raise ParameterError(f'{settings.path}: not the tune file {path} was started with '
                             '(tune_file in its user attributes): resume with that one')
    return study


def finish(study, trials: Sequence[Any], scores: Sequence[Dict[str, float]]) -> None:
    """Tell the study each trial's loss, with its pass rate and cvar as user attributes."""
    import optuna
    for trial, score in zip(trials, scores):
        handle = optuna.trial.Trial(study, trial._trial_id)
        for key in TRIAL_KEYS[1:]:
            handle.set_user_attr(key, score[key])
        study.tell(trial.number, score['loss'])


def fail_half_drawn(study, trial, missing: Sequence[str]) -> None:
    """Mark FAIL a trial a kill caught while its gains were drawn (``missing`` not written).

    Scored, its loss would be that of other gains than it holds. An enqueued trial (the
    baseline) is queued again, so that it is still the next one asked.
    """
    from optuna.trial import TrialState
    fixed = trial.system_attrs.get('fixed_params')
    if fixed:
        study.enqueue_trial(fixed, user_attrs=dict(trial.user_attrs))
    study.tell(trial.number, state=TrialState.FAIL)
    print(f"tune: trial {trial.number} was stopped while its gains were drawn (no "
          f"{', '.join(missing)}): marked FAIL" + (', queued again' if fixed else ''),
          file=sys.stderr)


def search(settings: TuneSettings, study, scorer: Scorer, progress: bool = True) -> None:
    """Score the trials a killed run left unfinished, then generations until ``trials`` are done.

    The first generation is the baseline alone (trial 0, enqueued); CMA-ES's generations follow,
    from the centre of the ranges (of their logarithms for log_uniform gains).
    """
    from optuna.trial import TrialState
    space = distributions(settings)
    unfinished = []
    for trial in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        missing = sorted(set(space) - set(trial.params))
        if missing:
            fail_half_drawn(study, trial, missing)
        else:
            unfinished.append(trial)
    if unfinished:
        finish(study, unfinished, scorer.scores(settings, [t.params for t in unfinished]))
    done = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
    meter = Progress(settings.trials, done)
    size = population(settings)
    while done < settings.trials:
        count = 1 if done == 0 else min(size, settings.trials - done)
        asked = [study.ask(space) for _ in range(count)]
        finish(study, asked, scorer.scores(settings, [t.params for t in asked]))
        done += count
        if progress:
            print(meter.line(done, study.best_trial, settings.objective.name), file=sys.stderr,
                  flush=True)


def certify(settings: TuneSettings, gains: Dict[str, Value], scorer: Scorer
            ) -> tuple:
    """The certification's rows and summary: ``gains`` on the fresh draws."""
    uset = settings.certification_set(gains)
    rows = scorer.rows([(uset, i) for i in range(settings.certify)])
    summary = summarize(uset, rows)
    failures = settings.certify - summary['passed']
    summary.update({'failures': failures,
                    'failure_probability_bound_95': failure_bound(failures, settings.certify)})
    return rows, summary


def best_scenario(settings: TuneSettings, gains: Dict[str, Value], certification: Dict[str, Any]
                  ) -> str:
    """best.yaml: the set's scenario file's plant, its controller's values with the tuned gains."""
    scenario = settings.uset.scenario
    values = controller_values(scenario, settings.uset.controller, gains)
    plant = read_parameter_file(scenario.path)['plant']
    header = (f'# Tuned by `tune {settings.path}` over {settings.uset.path} '
              f'({settings.trials} trials x {settings.draws} draws, objective '
              f'{settings.objective.name}).\n'
              f"# Certified on {settings.certify} fresh draws (seed {settings.certify_seed}): "
              f"pass rate {100 * certification['pass_rate_joint']:.1f} %, failure probability "
              f"<= {100 * certification['failure_probability_bound_95']:.2f} % at 95 % "
              'confidence.\n'
              f'# Tuned gains: {", ".join(f"{k} = {v:.6g}" for k, v in gains.items())}.\n')
    document = {'plant': {'ros__parameters': plant},
                'controller': {'ros__parameters': dict(values)}}
    return header + yaml.safe_dump(document, sort_keys=False)


def write_trials(settings: TuneSettings, study, path: Path) -> List[Any]:
    """trials.csv: number, state, gains, loss, pass rate, cvar_0.9 of every trial."""
    trials = study.get_trials(deepcopy=False)
    names = [d.name for d in settings.gains]
    with path.open('w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(['trial', 'state', *names, *TRIAL_KEYS])
        for t in trials:
            writer.writerow([t.number, t.state.name, *(t.params.get(n) for n in names),
                             t.value, *(t.user_attrs.get(k) for k in TRIAL_KEYS[1:])])
    return trials


def write_results(settings: TuneSettings, study, scorer: Scorer, out: Path, figures: bool,
                  started: float) -> Dict[str, Any]:
    """Certify the best trial; best.yaml, trials.csv, summary.json, the figures; the summary."""
    from optuna.trial import TrialState
    trials = write_trials(settings, study, out / 'trials.csv')
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    best = study.best_trial
    rows, certification = certify(settings, best.params, scorer)
    folder = out / 'certification'
    folder.mkdir(exist_ok=True)
    (folder / 'rows.jsonl').write_text(''.join(json.dumps(r) + '\n' for r in rows))
    (out / 'best.yaml').write_text(best_scenario(settings, best.params, certification))
    baseline = next(t for t in complete if t.user_attrs.get('baseline'))
    summary = {
        'tune': str(settings.path), 'sweep': str(settings.uset.path),
        'controller': settings.uset.controller, 'bars': settings.uset.bars,
        'objective': settings.objective.name, 'trials': len(complete), 'draws': settings.draws,
        'population': population(settings), 'seed': settings.seed,
        'wall_s': time.perf_counter() - started,
        'baseline': {'gains': baseline.params, 'objective': baseline.value,
                     'pass_rate': baseline.user_attrs['pass_rate']},
        'best': {'trial': best.number, 'gains': best.params, 'objective': best.value,
                 'pass_rate': best.user_attrs['pass_rate']},
        'objective_per_trial': [t.value for t in complete],
        'certification': {'runs': settings.certify, 'seed': settings.certify_seed,
                          **{k: certification[k] for k in (
                              'pass_rate', 'pass_rate_joint', 'passed', 'failures',
                              'failure_probability_bound_95', 'diverged', 'worst_runs')}}}
    (out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    if figures:
        from .output.sweep_figures import histograms
        from .output.tune_figures import objective_figure
        title = f'{settings.path.stem}: {settings.uset.scenario.name}, {settings.uset.controller}'
        objective_figure([t.number for t in complete], [t.value for t in complete],
                         [t.user_attrs['pass_rate'] for t in complete],
                         settings.objective.name, title, out / 'objective.png')
        histograms(rows, BAR_METRICS, settings.uset.bars,
                   f'{title}: best gains on {settings.certify} fresh draws',
                   folder / 'histograms.png')
    return summary


def summary_text(summary: Dict[str, Any]) -> str:
    """The baseline, the best trial and the certification, a few lines."""
    base, best, cert = summary['baseline'], summary['best'], summary['certification']
    gains = ', '.join(f'{k} = {v:.4g}' for k, v in best['gains'].items())
    return (f"baseline (trial 0): {summary['objective']} {base['objective']:.4g}, pass rate "
            f"{100 * base['pass_rate']:.1f} % on {summary['draws']} draws\n"
            f"best (trial {best['trial']}): {gains}: {summary['objective']} "
            f"{best['objective']:.4g}, pass rate {100 * best['pass_rate']:.1f} %\n"
            f"certified on {cert['runs']} fresh draws (seed {cert['seed']}): pass rate "
            f"{100 * cert['pass_rate_joint']:.1f} % ({cert['failures']} failures), failure "
            f"probability <= {100 * cert['failure_probability_bound_95']:.2f} % at 95 % "
            'confidence')


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='tune', description=__doc__.split('\n')[0])
    parser.add_argument('file', type=Path, metavar='TUNE.yaml', help='the tune file')
    parser.add_argument('--out', type=Path, default=None,
                        help='output folder (default: tune_out/STEM)')
    parser.add_argument('--workers', type=int, default=None,
                        help=f'worker processes (default: the cores, {os.cpu_count()}); 0 runs '
                        'in this process')
    parser.add_argument('--scheduler', default=None, metavar='ADDR',
                        help='a running Dask scheduler, e.g. tcp://HOST:8786')
    parser.add_argument('--resume', action='store_true',
                        help="continue the tune in DIR/study.db, scoring its unfinished trials")
    parser.add_argument('--no-figures', action='store_true', help='skip the PNG figures')
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 0:
        parser.error('--workers takes N >= 0')
    out = args.out or Path('tune_out') / args.file.stem
    try:
        settings = load_tune_file(args.file)
        settings.uset.check_runs()
        study = open_study(settings, out, args.resume)
    except ParameterError as err:
        print(f'tune: {err}', file=sys.stderr)
        return 2
    where = 'this process' if args.workers == 0 else args.scheduler or \
        f'a LocalCluster of {args.workers or os.cpu_count()} worker processes'
    print(f'tune: {settings.trials} trials of {len(settings.gains)} gains x {settings.draws} '
          f'draws of {settings.uset.path} ({settings.uset.duration:g} s), generations of '
          f'{population(settings)}, on {where}; study {out / STUDY}', file=sys.stderr)
    started = time.perf_counter()
    backend = contextlib.nullcontext() if args.workers == 0 else \
        dask_client(args.workers, args.scheduler)
    try:
        with backend as client:
            scorer = Scorer(client)
            search(settings, study, scorer)
            summary = write_results(settings, study, scorer, out, not args.no_figures, started)
    except KeyboardInterrupt:
        print(f'\ntune: stopped; the finished trials are in {out / STUDY}: --resume goes on',
              file=sys.stderr)
        return 130
    print(summary_text(summary))
    print(f"{summary['trials']} trials in {summary['wall_s']:.0f} s; wrote {out / 'best.yaml'}, "
          f"{out / 'trials.csv'}, {out / 'summary.json'}"
          + ('' if args.no_figures else ' and figures'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
