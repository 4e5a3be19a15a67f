# The realistic joint: the physical PM pair of config/physical.yaml (12 V valve, the
# paper's dead-zone) read by a 16-bit encoder (2 pi / 65536 rad per count), published one control
# period late, and no velocity sensor. The controller estimates the velocity with the
# extended-state observer (velocity_source: observer), predicting over the known delay, with a
# dead-zone of half a count on the innovation (docs/actuator_sensor.md). With the observer the
# robust term's loop gain must stay below the observer's bandwidth, so this file lowers it (alpha
# 1.197 instead of 0.12, zeta_max 1.687) and lets NN1 learn faster instead (docs/actuator_sensor.md
# §8, §12).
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
    position_resolution: 9.587379924285257e-05   # rad: 16-bit encoder, 2 pi / 65536
    measurement_delay: 1        # control periods
    velocity_measured: false    # joint_states carries no velocity

controller:
  ros__parameters:
    law: adaptive_inverse
    preset: inverse_observer    # the inverse preset with leak_zeta 0.01, branch_filter 0.2 s
    # over the preset, tuned over the realistic joint's set (`tune
    # config/tune/realistic_joint.yaml`, then `realistic_joint_local.yaml`: its trial 164 of 165;
    # docs/actuator_sensor.md §12):
    alpha: 1.197                # robust gain zeta p^2 / alpha far below the preset's
    rate_va: 295.1              # NN1 learns the joint's dynamics instead
    rate_zeta: 0.2067
    feedback_gain: 18.81        # K_r
    k: 10.39
    branch_filter: 0.15         # s: the tune's 0.06133 raised by hand (600 s, §12)
    rate_breakpoint: 473.4      # the inverse learns its breakpoints and slopes slower
    rate_slope: 0.4662
    inverse_normalization: 0.01333  # rad/s
    inverse_smoothing: 0.03187  # V
    # projection instead of leakage: NN1's output weights on the ball ||V_a|| <= va_max, zeta
    # below zeta_max, no leak of either (docs/actuator_sensor.md §11, §12)
    leak_va: 0.0
    leak_zeta: 0.0
    va_max: 1.491
    command_limit: 12.0         # V: the valve's range (input_limit), known to the controller
    inverse_update_margin: 0.02 # adaptive_inverse: learn only where the branch is clear
    zeta_max: 1.687             # prior bound of zeta (tuned)
    velocity_source: observer
    observer_bandwidth: 59.03   # rad/s (tuned)
    observer_input_gain: 1.0    # rad/s^2/V: nominal b_n, at or below the loop's b0 m q
    observer_deadband: 4.79e-05 # rad: half a count
    observer_delay: 1           # the known measurement delay, control periods
    observer_inverse_from_intended: true  # adaptive_inverse learns from an observer without D_hat
    reference: sine
    reference_amplitude: 1.0
    reference_frequency: 1.0
