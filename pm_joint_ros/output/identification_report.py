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

"""identify's report.md and its figure: estimates, intervals, residual, validation fit."""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Mapping, Optional, Sequence

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from ..core.identification import (COMBINATION_TEXT, COMBINATIONS, Fit,  # noqa: E402
                                   Recording, SEGMENT_SECONDS, VALIDATION_WINDOW, Validation,
                                   describe_fixed)
from .tables import markdown_table  # noqa: E402

FIGURE = 'identification.png'
LEFT_OUT = {
    'normalized': 'b0 (only b0 s_l and b0 s_r are determined), the disturbance frequency w_d, '
                  'the valve limit; noise beyond the quantization, any unmodelled friction or '
                  'hysteresis shows as residual above the floor',
    'physical': 'Ic (every torque scales with 1/Ic: k0 and the damping are per the nominal '
                'Ic), u0, kv (the pressure clamp at V = u0 / kv), the force factors, eps0, l0, '
                'the disturbance frequency w_d, the valve limit; the lever arm rests on the '
                "drive's y^2 curvature, about 0.3 % of the drive at 1 rad",
}


def _number(x: float) -> str:
    return f'{x:.6g}'


def _figure(out: Path, fitted: Validation, validations: Sequence[Validation],
            resolution: float) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True, constrained_layout=True)
    scale, unit = (1.0 / resolution, 'counts') if resolution > 0 else (1.0, 'rad')
    for part, label, colour in [(fitted, 'fitted segments', 'C0')] + [
            (v, 'validation' if i == 0 else None, 'C2') for i, v in enumerate(validations)]:
        axes[0].plot(part.t, part.measured, 'k.', markersize=1, label=None)
        axes[0].plot(part.t, part.simulated, color=colour, linewidth=0.8, label=label)
        axes[1].plot(part.t, (part.measured - part.simulated) * scale, color=colour,
                     linewidth=0.5)
    axes[0].set(ylabel='angle (rad)', title='measured (dots) and simulated angle')
    axes[0].legend(loc='upper right')
    if resolution > 0:
        for level in (-0.5, 0.5):
            axes[1].axhline(level, color='k', linestyle=':', linewidth=0.8)
    axes[1].set(xlabel='t (s)', ylabel=f'residual ({unit})',
                title='measured - simulated (dotted: half a count, the quantization)')
    fig.savefig(out / FIGURE, dpi=110)
    plt.close(fig)


def write_report(out: Path, fit: Fit, recordings: Sequence[Recording], nominal: Path,
                 fitted: Validation, validations: Mapping[str, Validation],
                 refused: Optional[str]) -> Path:
    """report.md (and the figure) of an identification; ``refused``: why no scenario file."""
    out.mkdir(parents=True, exist_ok=True)
    _figure(out, fitted, list(validations.values()), fit.resolution)
    bits = math.log2(2 * math.pi / fit.resolution) if fit.resolution > 0 else math.nan
    status = f'**No scenario file written**: {refused}' if refused else \
        'Written: `identified.yaml` (scenario file), `sweep.yaml` (the 95 % intervals).'
    lines = [f'# Identification: {fit.structure.model} model', '', status, '',
             f'Nominal scenario `{nominal}`; {len(recordings)} recording(s); fitted in '
             f'{fit.seconds:.1f} s; {fit.segments} segments of {SEGMENT_SECONDS:g} s (multiple '
             'shooting), started from the equation-error fit.', '',
             markdown_table(['recording', 'samples', 'seconds'], 1,
                            [[r.name, len(r.t), len(r.t) * r.period] for r in recordings]),
             '', '## Sensor', '',
             f'Resolution {fit.resolution:.12g} rad'
             + (f' (2 pi / 2^{bits:.0f}: a {bits:.0f}-bit encoder)'
                if math.isfinite(bits) and abs(bits - round(bits)) < 1e-9 else '')
             + f', delay {fit.delay} control period(s) of {fit.period * 1e3:g} ms, velocity '
             f"{'measured' if fit.velocity_measured else 'not measured'}. Delays fitted: "
             + ', '.join(f'{d}: residual {c:.3g} rad' for d, c in sorted(fit.delay_costs.items()))
             + '.', '', '## Identifiable combinations', '',
             'What the data determine (95 % intervals from the Jacobian at the optimum; the '
             'equation-error fit was the initial guess):', '']
    low = fit.combinations - 1.96 * fit.combination_std
    high = fit.combinations + 1.96 * fit.combination_std
    lines.append(markdown_table(
        ['combination', 'estimate', '95 % low', '95 % high', 'initial guess'], 1,
        [[COMBINATION_TEXT[n], _number(fit.combinations[i]), _number(low[i]), _number(high[i]),
          _number(fit.equation_error[i])] for i, n in enumerate(COMBINATIONS)]))
    values = fit.scenario_values()
    lines += ['', 'As the scenario file has them (fitted parameters):', '',
              markdown_table(['parameter', 'value', '95 % +-'], 1, [
                  [name, _number(values[name]), _number(1.96 * std)]
                  for name, std in fit.scenario_std.items()]),
              '', f'Fixed at the nominal values: {", ".join(describe_fixed(fit.structure))}.',
              '', f'What the model leaves out: {LEFT_OUT[fit.structure.model]}.', '',
              '## Residual and validation', '',
              f'Residual of the fitted segments {fit.residual:.4g} rad rms; the encoder\'s floor '
              f'(quantization, resolution / sqrt 12) {fit.floor:.4g} rad: '
              + (f'{fit.residual_ratio:.3g} x the floor.' if fit.floor > 0 else
                 'no lattice found, so no floor to compare with.'), '',
              f'Validation: free runs of {VALIDATION_WINDOW:g} s over the held-out part (and '
              'each `--check` recording), each '
              'from its estimated initial state (compare\'s default), fit = 100 (1 - ||y - '
              'y_hat|| / ||y - mean y||). A fit percentage alone proves little (a wrong '
              'minimum still scores 98-99 %): the residual against the floor, and the fit on '
              'another recording with another reference, are the test.', '']
    if validations:
        lines.append(markdown_table(['recording', 'fit %', 'residual / floor'], 1, [
            [name, f'{v.fit_percent:.3f}',
             f'{v.residual / fit.floor:.3g}' if fit.floor > 0 else '-']
            for name, v in validations.items()]))
    else:
        lines.append('None held out (`--validation 0`).')
    lines += ['', f'![identification]({FIGURE})', '',
              'Measured and simulated angle (fitted segments, then the validation windows); '
              'the residual.']
    report = out / 'report.md'
    report.write_text('\n'.join(lines) + '\n')
    return report


def summary_lines(fit: Fit, validations: Mapping[str, Validation]) -> List[str]:
    """What the command prints: the combinations, the residual, the validation fit."""
    lines = [f'{COMBINATION_TEXT[n]:22s} {fit.combinations[i]:12.6g} +- '
             f'{1.96 * fit.combination_std[i]:.2g}' for i, n in enumerate(COMBINATIONS)]
    lines.append(f'resolution {fit.resolution:.12g} rad, delay {fit.delay}, residual '
                 f'{fit.residual:.3g} rad' + (f' = {fit.residual_ratio:.3g} x the floor'
                                              if fit.floor > 0 else ''))
    lines += [f'validation {name}: fit {v.fit_percent:.3f} %' for name, v in validations.items()]
    return lines
