# The physical PM pair of eqs. (1)-(3) with the paper's dead-zone b1 = -3, b2 = 4.
#
# The paper gives no physical values; these are chosen to be plausible and documented:
# * Force model: Tondu-Lopez static model of a McKibben muscle, F = P pi r0^2 (a (1 - eps)^2 - b),
#   a = 3 / tan^2(alpha0), b = 1 / sin^2(alpha0), with inner radius r0 = 10 mm and braid angle
#   alpha0 = 20 deg. Expanding in eps gives kf1 = pi r0^2 a, kf2 = -2 pi r0^2 a, kf3 = pi r0^2 (a - b).
# * Preload P_b0 = k0 u0 = 1 bar at u0 = 5 V; k0 kv = 1.5e4 Pa/V, so +-6.7 V of actuator output
#   swings one muscle between 0 and 2 bar. Beyond that a pressure would go negative: it is clamped.
# * Muscle length 0.4 m at 10 % initial contraction, lever arm 15 mm, a limb of 0.7 kg m^2,
#   viscous damping 0.45 N m s/rad.
# The valve's 12 V range is known to the controller (command_limit; docs/actuator_sensor.md).
# Linearized at theta = 0 (docs/design.md §1): b0 = 1.97, d1 = -2.05, d2 = -0.64 — the order of the paper's
# cases. Note d1 < 0: a real antagonistic pair is a restoring spring, unlike the paper's d1 > 0.
/**:
  ros__parameters:
    control_rate: 1000.0

plant:
  ros__parameters:
    model: physical
    k0: 20000.0                 # Pa/V
    u0: 5.0                     # V
    kv: 0.75
    kf1: 0.0071144182           # m^2
    kf2: -0.0142288364          # m^2
    kf3: 0.0044287862           # m^2
    kf4: 0.0                    # N, cancels in F1 - F2
    eps0: 0.1
    l0: 0.4                     # m
    radius: 0.015               # m
    inertia: 0.7                # kg m^2
    damping: 0.45               # N m s/rad
    deadzone_lower: -3.0
    deadzone_upper: 4.0
    slope_lower: 1.0
    slope_upper: 1.0
    input_limit: 12.0           # V: the valve's command range
    disturbance_amplitude: 0.2
    disturbance_frequency: 1.0
    initial_position: 1.0
    initial_velocity: 0.0
    integration_step: 0.001

controller:
  ros__parameters:
    law: adaptive_nn
    preset: default
    command_limit: 12.0         # V: the valve's range (input_limit), known to the controller
    inverse_update_margin: 0.02 # adaptive_inverse: learn only where the branch is clear
    zeta_max: 2.2               # prior bound of zeta: T b0 m q (K_r + zeta p^2 / alpha) < 2
    reference: sine
    reference_amplitude: 1.0
    reference_frequency: 1.0
