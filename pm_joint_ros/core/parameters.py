"""Every parameter of the plant and the controller, and the one place that turns values into them.

The study reads scenario files through ``scenarios.py``; the nodes declare the same
:class:`ParameterSpec` entries as ROS parameters and build their core objects from them with the
same ``build_*`` functions.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from .control_law import PRESETS, AdaptiveController, Gains, Law, NetworkStructure
from .deadzone import Actuator, DeadZone
from .deadzone_inverse import InverseBounds
from .model import Disturbance, MusclePair, NormalizedPlant, PhysicalPlant
from .reference import MinimumJerkStep, MultiSine, Reference, Sine
from .simulation import PlantSetup

Value = Union[bool, int, float, str, List[float]]


class ParameterError(ValueError):
    """A parameter value that is refused, with the reason in one readable line."""


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: its default (which fixes its type), what it means and what is allowed."""

    name: str
    default: Value
    description: str
    low: Optional[float] = None
    high: Optional[float] = None
    choices: Tuple[str, ...] = ()
    dynamic: bool = False          # may change while the node runs

    @property
    def allowed(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(self.choices)
        if self.low is not None:
            return f'{type(self.default).__name__} in [{self.low:g}, {self.high:g}]'
        return type(self.default).__name__

    def check(self, value: Any) -> Value:
        """The value if it is allowed; otherwise ParameterError naming the parameter."""
        expected = type(self.default)
        wrong_type = (isinstance(value, bool) != (expected is bool)
                      or (expected is float and not isinstance(value, float))
                      or (expected is int and not isinstance(value, int))
                      or (expected is str and not isinstance(value, str))
                      or (expected is list and not (isinstance(value, (list, tuple)) and all(
                          isinstance(x, float) for x in value))))
        if wrong_type:
            hint = ' (write it with a decimal point, e.g. 8.0)' if expected is float and \
                isinstance(value, int) and not isinstance(value, bool) else ''
            raise ParameterError(f"parameter '{self.name}' = {value!r} has the wrong type: "
                                 f'expected {self.allowed}{hint}')
        if self.choices and value not in self.choices:
            raise ParameterError(f"parameter '{self.name}' = {value!r} is not allowed: "
                                 f'expected {self.allowed}')
        if self.low is not None and not (self.low <= value <= self.high):
            raise ParameterError(f"parameter '{self.name}' = {value!r} is out of range: "
                                 f'expected {self.allowed}')
        return list(value) if expected is list else value


def _gain_spec(name: str, description: str, low: float, high: float) -> ParameterSpec:
    return ParameterSpec(name, getattr(PRESETS['default'], name), description + ' (default: '
                         "from the preset)", low, high, dynamic=True)


CONTROL_RATE = ParameterSpec('control_rate', 1000.0, 'Control rate in Hz: the controller samples '
                             'the state and holds its command for 1/control_rate s', 1.0, 1e5)

CONTROLLER_PARAMETERS: Tuple[ParameterSpec, ...] = (
    CONTROL_RATE,
    ParameterSpec('law', Law.ADAPTIVE_NN.value, 'Control law: the paper\'s adaptive_nn, the '
                  'ablations pd and nn_no_compensator, or adaptive_inverse (nn_no_compensator '
                  'followed by an adaptive dead-zone inverse)',
                  choices=tuple(x.value for x in Law)),
    ParameterSpec('preset', 'default', 'Gain preset: paper (Sec. IV as printed), default '
                  '(alpha = 0.1, positive leakages) or inverse (the default with alpha = 0.12, '
                  'for adaptive_inverse)', choices=tuple(PRESETS)),
    _gain_spec('k', 'k of (7): filtered error r = k e1 + e2, 1/s', 1e-3, 1e3),
    _gain_spec('feedback_gain', 'K_r of (13): feedback on r, 1/s', 0.0, 1e4),
    _gain_spec('rate_va', 'gamma_Va: learning rate of NN1 output weights (14)', 0.0, 1e3),
    _gain_spec('rate_vb', 'gamma_Vb: learning rate of NN2 output weights (17)', 0.0, 1e3),
    _gain_spec('rate_wb', 'gamma_Wb: learning rate of NN2 input weights (18)', 0.0, 1e3),
    _gain_spec('rate_zeta', 'gamma_zeta: learning rate of the robust gain (23)', 0.0, 1e3),
    _gain_spec('leak_va', 'I_Va: leakage of (14)', -1.0, 1e2),
    _gain_spec('leak_vb', 'I_Vb: leakage of (17); negative values grow without bound', -1.0, 1e2),
    _gain_spec('leak_wb', 'I_Wb: leakage of (18); negative values grow without bound', -1.0, 1e2),
    _gain_spec('leak_zeta', 'I_zeta: leakage of (23)', -1.0, 1e2),
    _gain_spec('alpha', 'alpha: smoothing width of tanh in the robust term (22) and scale of '
               'r in Y2', 1e-4, 1e2),
    _gain_spec('xi', 'xi: constant input of NN2 (Y2)', -1e2, 1e2),
    _gain_spec('rate_breakpoint', 'gamma_b: learning rate of the estimated dead-zone '
               'breakpoints (adaptive_inverse)', 0.0, 1e6),
    _gain_spec('rate_slope', 'gamma_q: learning rate of the estimated inverse slopes 1/m '
               '(adaptive_inverse)', 0.0, 1e6),
    _gain_spec('inverse_smoothing', 'epsilon: width of the smooth switch between the two '
               'branches of the inverse (adaptive_inverse), V', 1e-4, 1e2),
    _gain_spec('branch_filter', 'tau: time constant of the low-pass of the desired output that '
               'chooses the branch of the inverse (adaptive_inverse), s', 1e-6, 1e2),
    _gain_spec('inverse_normalization', 'r_n: the inverse update is divided by 1 + (r/r_n)^2 '
               '(adaptive_inverse), rad/s', 1e-6, 1e6),
    ParameterSpec('hidden_dynamics', 11, 'n: hidden units of NN1 (fixed once started)', 1, 10000),
    ParameterSpec('hidden_compensator', 21, 'm: hidden units of NN2 (fixed once started)',
                  1, 10000),
    ParameterSpec('initialization', 'constant', 'Initial weights: constant (the paper: every W '
                  'initial_input_weight, every V initial_output_weight) or random (W uniform in '
                  '+-initial_input_weight, seeded)', choices=('constant', 'random')),
    ParameterSpec('initial_output_weight', -0.1, 'Initial value of every V entry', -1e3, 1e3),
    ParameterSpec('initial_input_weight', 0.1, 'Initial W entries (constant) or their '
                  'half-width (random)', -1e3, 1e3),
    ParameterSpec('seed', 0, 'Seed of the random initialization', 0, 2**31 - 1),
    ParameterSpec('state_timeout', 0.5, 'Seconds (of the node clock) without a valid '
                  'joint_states after which the controller stops commanding (publishes 0 V '
                  'once); 0 disables', 0.0, 3600.0, dynamic=True),
    ParameterSpec('inverse_slope_min', 0.25, 'adaptive_inverse: prior lower bound of the '
                  'dead-zone slopes (projection; fixed once started)', 1e-3, 1e3),
    ParameterSpec('inverse_slope_max', 2.0, 'adaptive_inverse: prior upper bound of the '
                  'dead-zone slopes, also the initial estimate (projection; fixed once started)',
                  1e-3, 1e3),
    ParameterSpec('inverse_breakpoint_max', 20.0, 'adaptive_inverse: prior bound of |b1|, '
                  '|b2| (projection; fixed once started), V', 0.0, 1e4),
    ParameterSpec('reference', 'sine', 'Reference trajectory theta_d(t): sine, multisine or '
                  'min_jerk_step', choices=('sine', 'multisine', 'min_jerk_step')),
    ParameterSpec('reference_amplitude', 1.0, 'Sine amplitude, rad', 0.0, 10.0),
    ParameterSpec('reference_frequency', 1.0, 'Sine angular frequency, rad/s', 0.0, 1e3),
    ParameterSpec('reference_offset', 0.0, 'Offset of the sine and the multisine, rad',
                  -10.0, 10.0),
    ParameterSpec('reference_phase', 0.0, 'Sine phase, rad', -10.0, 10.0),
    ParameterSpec('multisine_amplitudes', [0.5, 0.3], 'Multisine amplitudes, rad'),
    ParameterSpec('multisine_frequencies', [1.0, 2.7], 'Multisine angular frequencies, rad/s'),
    ParameterSpec('step_start', 0.0, 'Minimum-jerk step: start angle, rad', -10.0, 10.0),
    ParameterSpec('step_goal', 0.5, 'Minimum-jerk step: goal angle, rad', -10.0, 10.0),
    ParameterSpec('step_time', 1.0, 'Minimum-jerk step: start time, s', 0.0, 1e6),
    ParameterSpec('step_duration', 1.0, 'Minimum-jerk step: duration, s', 1e-3, 1e6),
)

PLANT_PARAMETERS: Tuple[ParameterSpec, ...] = (
    CONTROL_RATE,
    ParameterSpec('model', 'normalized', 'Plant form: normalized (b0, d1, d2) or physical (the '
                  'PM pair of eqs. 1-3)', choices=('normalized', 'physical')),
    ParameterSpec('b0', 2.0, 'Normalized form: input gain b0, rad/s^2/V', 1e-6, 1e4),
    ParameterSpec('d1', 0.1, 'Normalized form: g = d1 y1 + d2 y2, 1/s^2', -1e4, 1e4),
    ParameterSpec('d2', 0.65, 'Normalized form: g = d1 y1 + d2 y2, 1/s', -1e4, 1e4),
    ParameterSpec('k0', 2e4, 'Physical: pressure per volt k0, Pa/V', 1e-6, 1e9),
    ParameterSpec('u0', 5.0, 'Physical: preload voltage u0 (P_b0 = k0 u0), V', 0.0, 1e4),
    ParameterSpec('kv', 0.75, 'Physical: voltage distribution coefficient kv', 1e-9, 1e6),
    ParameterSpec('kf1', 7.1e-3, 'Physical: force factor kf1, m^2', -1.0, 1.0),
    ParameterSpec('kf2', -1.42e-2, 'Physical: force factor kf2, m^2', -1.0, 1.0),
    ParameterSpec('kf3', 4.41e-3, 'Physical: force factor kf3, m^2', -1.0, 1.0),
    ParameterSpec('kf4', 0.0, 'Physical: force offset kf4, N', -1e5, 1e5),
    ParameterSpec('eps0', 0.1, 'Physical: initial contraction ratio eps0', 0.0, 0.5),
    ParameterSpec('l0', 0.4, 'Physical: initial muscle length l0, m', 1e-3, 10.0),
    ParameterSpec('radius', 0.015, 'Physical: lever arm R, m', 1e-4, 10.0),
    ParameterSpec('inertia', 0.7, 'Physical: moment of inertia Ic, kg m^2', 1e-6, 1e4),
    ParameterSpec('damping', 0.45, 'Physical: damping Kd, N m s/rad', 0.0, 1e4),
    ParameterSpec('deadzone_lower', 0.0, 'Dead-zone lower bound b1 (<= 0), V', -1e3, 0.0,
                  dynamic=True),
    ParameterSpec('deadzone_upper', 0.0, 'Dead-zone upper bound b2 (>= 0), V', 0.0, 1e3,
                  dynamic=True),
    ParameterSpec('slope_lower', 1.0, 'Dead-zone slope below b1', 1e-3, 1e3, dynamic=True),
    ParameterSpec('slope_upper', 1.0, 'Dead-zone slope above b2', 1e-3, 1e3, dynamic=True),
    ParameterSpec('input_limit', 0.0, 'Valve input limit |u| <= input_limit before the '
                  'dead-zone, V; 0 means none', 0.0, 1e6, dynamic=True),
    ParameterSpec('disturbance_amplitude', 0.2, 'A_d of d = A_d sin(y1 + y2) cos(w_d t), '
                  'rad/s^2', -1e3, 1e3, dynamic=True),
    ParameterSpec('disturbance_frequency', 1.0, 'w_d of the disturbance, rad/s', 0.0, 1e3,
                  dynamic=True),
    ParameterSpec('initial_position', 1.0, 'theta(0), rad', -10.0, 10.0),
    ParameterSpec('initial_velocity', 0.0, "theta'(0), rad/s", -100.0, 100.0),
    ParameterSpec('integration_step', 1e-3, 'Largest RK4 step, s (the hold period is split '
                  'into equal steps no larger)', 1e-6, 1e-3),
    ParameterSpec('time_mode', 'wall', 'wall: integrate on a wall timer; sim: own /clock and '
                  'advance one control period per command (lockstep with the controller)',
                  choices=('wall', 'sim')),
    ParameterSpec('real_time_factor', 0.0, 'sim mode: simulated seconds per wall second; 0 runs '
                  'as fast as the controller answers', 0.0, 1e4, dynamic=True),
    ParameterSpec('command_timeout', 0.5, 'wall mode: seconds without a voltage_command after '
                  'which the safe input 0 V is applied; 0 disables', 0.0, 3600.0, dynamic=True),
    ParameterSpec('start_subscribers', 1, 'sim mode: start the lockstep once joint_states has '
                  'this many subscribers (the controller, plus any monitor or recorder)', 1, 100),
    ParameterSpec('publish_rate', 1000.0, 'wall mode: rate of the integration timer and of '
                  'joint_states, Hz', 1.0, 1e4),
)

SCENARIO_NODES = ('plant', 'controller')
SPECS: Dict[str, Tuple[ParameterSpec, ...]] = {'plant': PLANT_PARAMETERS,
                                               'controller': CONTROLLER_PARAMETERS}


_GAIN_NAMES = frozenset(f.name for f in fields(Gains))


def defaults(specs: Sequence[ParameterSpec], preset: str = 'default') -> Dict[str, Value]:
    """Default values; the gains take the given preset's values."""
    gains = PRESETS[preset]
    return {s.name: getattr(gains, s.name) if s.name in _GAIN_NAMES else s.default
            for s in specs}


def resolve(specs: Sequence[ParameterSpec], given: Mapping[str, Any]) -> Dict[str, Value]:
    """Checked values of every spec: ``given`` over the defaults (gains over the preset's).

    Names not in ``specs`` are refused, so a typo does not pass unnoticed.
    """
    known = {s.name for s in specs}
    unknown = sorted(set(given) - known)
    if unknown:
        raise ParameterError(f"unknown parameter '{unknown[0]}': expected one of "
                             + ', '.join(sorted(known)))
    by_name = {s.name: s for s in specs}
    preset = by_name['preset'].check(given['preset']) if 'preset' in given and \
        'preset' in by_name else 'default'
    values = defaults(specs, preset)
    for name, value in given.items():
        if name in by_name:
            values[name] = by_name[name].check(value)
    return values


def build_gains(values: Mapping[str, Value]) -> Gains:
    return Gains(**{name: float(values[name]) for name in _GAIN_NAMES})


def build_structure(values: Mapping[str, Value]) -> NetworkStructure:
    return NetworkStructure(int(values['hidden_dynamics']), int(values['hidden_compensator']),
                            str(values['initialization']), float(values['initial_output_weight']),
                            float(values['initial_input_weight']), int(values['seed']))


def build_inverse_bounds(values: Mapping[str, Value]) -> InverseBounds:
    return InverseBounds(float(values['inverse_slope_min']), float(values['inverse_slope_max']),
                         float(values['inverse_breakpoint_max']))


def build_controller(values: Mapping[str, Value]) -> AdaptiveController:
    return AdaptiveController(build_gains(values), build_structure(values), Law(values['law']),
                              build_inverse_bounds(values))


def build_reference(values: Mapping[str, Value]) -> Reference:
    kind = values['reference']
    if kind == 'sine':
        return Sine(float(values['reference_amplitude']), float(values['reference_frequency']),
                    float(values['reference_offset']), float(values['reference_phase']))
    if kind == 'multisine':
        return MultiSine(tuple(values['multisine_amplitudes']),
                         tuple(values['multisine_frequencies']), float(values['reference_offset']))
    return MinimumJerkStep(float(values['step_start']), float(values['step_goal']),
                           float(values['step_time']), float(values['step_duration']))


def build_muscles(values: Mapping[str, Value]) -> MusclePair:
    return MusclePair(*(float(values[f.name]) for f in fields(MusclePair)))


def build_actuator(values: Mapping[str, Value]) -> Actuator:
    try:
        deadzone = DeadZone(float(values['deadzone_lower']), float(values['deadzone_upper']),
                            float(values['slope_lower']), float(values['slope_upper']))
        return Actuator(deadzone, float(values['input_limit']))
    except ValueError as err:
        raise ParameterError(str(err)) from None


def build_plant(values: Mapping[str, Value]) -> PlantSetup:
    disturbance = Disturbance(float(values['disturbance_amplitude']),
                              float(values['disturbance_frequency']))
    if values['model'] == 'physical':
        plant = PhysicalPlant(build_muscles(values), disturbance)
    else:
        plant = NormalizedPlant(float(values['b0']), float(values['d1']), float(values['d2']),
                                disturbance)
    return PlantSetup(plant, build_actuator(values),
                      (float(values['initial_position']), float(values['initial_velocity'])),
                      float(values['integration_step']))
