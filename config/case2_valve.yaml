# Case 2 of the paper with its dead-zone b1 = -3, b2 = 4, behind a real valve: the command range is
# 12 V. The valve clips the command (input_limit) and the controller knows its range
# (command_limit): every law publishes |u| <= 12 V and its adaptation is saturation-aware
# (docs/actuator_sensor.md). Exact sensor.
# A ROS 2 parameter file: `--ros-args --params-file config/case2_valve.yaml`.
/**:
  ros__parameters:
    control_rate: 1000.0        # Hz, shared by plant (lockstep period) and controller

plant:
  ros__parameters:
    model: normalized
    b0: 3.0
    d1: 0.88
    d2: 0.3
    deadzone_lower: -3.0        # b1, m1(u) = u - b1
    deadzone_upper: 4.0         # b2, m2(u) = u - b2
    slope_lower: 1.0
    slope_upper: 1.0
    input_limit: 12.0           # V: the valve's command range
    disturbance_amplitude: 0.2  # d = 0.2 sin(y1 + y2) cos(t)
    disturbance_frequency: 1.0
    initial_position: 1.0       # y(0) = [1, 0]
    initial_velocity: 0.0
    integration_step: 0.001

controller:
  ros__parameters:
    law: adaptive_inverse
    preset: inverse_valve       # the inverse preset with leak_zeta 0.01
    # over the preset, tuned over the random dead-zones of this joint behind the valve (`tune
    # config/tune/case2_valve.yaml`, trial 188 of 200; docs/tuning.md):
    k: 4.523                    # 1/s
    feedback_gain: 8.411        # K_r
    alpha: 0.08284
    rate_va: 2.676
    rate_zeta: 0.2928
    command_limit: 12.0         # V: the valve's range, known to the controller
    inverse_update_margin: 0.02 # the inverse learns only where its branch is clear
    zeta_max: 2.559             # prior bound of zeta (tuned)
    reference: sine            # theta_d = sin(t)
    reference_amplitude: 1.0
    reference_frequency: 1.0
