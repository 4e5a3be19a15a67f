# Case 1 of the paper with its dead-zone b1 = -3, b2 = 4, read by a 16-bit encoder (2 pi / 65536
# rad per count) published one control period late, and no velocity sensor. No valve
# limit. The controller estimates the velocity with the extended-state observer (velocity_source:
# observer) predicting over the known delay, with a dead-zone of half a count on the innovation,
# and runs the preset inverse_observer (docs/actuator_sensor.md).
/**:
  ros__parameters:
    control_rate: 1000.0        # Hz, shared by plant (lockstep period) and controller

plant:
  ros__parameters:
    model: normalized
    b0: 2.0
    d1: 0.1
    d2: 0.65
    deadzone_lower: -3.0        # b1, m1(u) = u - b1
    deadzone_upper: 4.0         # b2, m2(u) = u - b2
    slope_lower: 1.0
    slope_upper: 1.0
    input_limit: 0.0            # V; 0 = no valve limit, as in the paper
    disturbance_amplitude: 0.2  # d = 0.2 sin(y1 + y2) cos(t)
    disturbance_frequency: 1.0
    initial_position: 1.0       # y(0) = [1, 0]
    initial_velocity: 0.0
    integration_step: 0.001
    position_resolution: 9.587379924285257e-05   # rad: 16-bit encoder, 2 pi / 65536
    measurement_delay: 1        # control periods
    velocity_measured: false    # joint_states carries no velocity

controller:
  ros__parameters:
    law: adaptive_inverse
    preset: inverse_observer    # the inverse preset with leak_zeta 0.01, branch_filter 0.2 s
    # over the preset, tuned over the random dead-zones of this joint (`tune
    # config/tune/case1_encoder.yaml`, trial 183 of 200; docs/actuator_sensor.md §12):
    k: 7.954                    # 1/s
    feedback_gain: 7.631        # K_r
    alpha: 0.2394
    rate_va: 0.983
    rate_zeta: 0.1891
    branch_filter: 0.2629       # s
    zeta_max: 2.976             # prior bound of zeta (projection)
    # projection instead of leakage: no leak of NN1's weights or zeta; zeta_max bounds zeta
    # (with the preset's leaks zeta and NN1 drained over 600 s, docs/actuator_sensor.md §12)
    leak_va: 0.0
    leak_zeta: 0.0
    inverse_update_margin: 0.02 # the inverse learns only where its branch is clear
    velocity_source: observer
    observer_bandwidth: 38.64   # rad/s (tuned)
    observer_input_gain: 1.0    # rad/s^2/V: nominal b_n, at or below the loop's b0 m q
    observer_deadband: 4.79e-05 # rad: half a count
    observer_delay: 1           # the known measurement delay, control periods
    reference: sine            # theta_d = sin(t)
    reference_amplitude: 1.0
    reference_frequency: 1.0
