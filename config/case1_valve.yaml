# Case 1 of the paper with its dead-zone b1 = -3, b2 = 4, behind a real valve: the command range is
# 12 V. The valve clips the command (input_limit) and the controller knows its range
# (command_limit): every law publishes |u| <= 12 V and its adaptation is saturation-aware
# (docs/actuator_sensor.md). Exact sensor.
# A ROS 2 parameter file: `--ros-args --params-file config/case1_valve.yaml`.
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
    # config/tune/case1_valve.yaml`, trial 185 of 200; docs/tuning.md):
    k: 5.488                    # 1/s
    feedback_gain: 30.79        # K_r
    alpha: 0.1589
    rate_va: 9.489
    rate_zeta: 0.5212
    command_limit: 12.0         # V: the valve's range, known to the controller
    inverse_update_margin: 0.02 # the inverse learns only where its branch is clear
    zeta_max: 2.981             # prior bound of zeta (tuned)
    reference: sine            # theta_d = sin(t)
    reference_amplitude: 1.0
    reference_frequency: 1.0
