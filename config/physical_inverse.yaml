# The physical PM pair of config/physical.yaml (12 V valve, the paper's dead-zone) under the
# adaptive dead-zone inverse (adaptive_inverse over inverse_valve), its gains tuned over
# real_actuator's random physical joints (inertia, damping, lever radius and k0 each x U[0.7, 1.3]):
# `tune config/tune/real_actuator.yaml`, trial 193 of 200, from the preset (docs/tuning.md).
# The plant is physical.yaml's, whose header says where its values come from.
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
    law: adaptive_inverse
    preset: inverse_valve       # the inverse preset with leak_zeta 0.01
    # over the preset, tuned over real_actuator's joints (trial 193; docs/tuning.md):
    k: 23.06                    # 1/s
    feedback_gain: 47.11        # K_r
    alpha: 0.3512
    rate_va: 228.3
    rate_zeta: 0.01594
    command_limit: 12.0         # V: the valve's range (input_limit), known to the controller
    inverse_update_margin: 0.02 # the inverse learns only where its branch is clear
    zeta_max: 2.2               # prior bound of zeta: T b0 m q (K_r + zeta p^2 / alpha) < 2
    reference: sine
    reference_amplitude: 1.0
    reference_frequency: 1.0
