# Paper, Sec. IV-B, Case 2 with the dead-zone b1 = -3, b2 = 4 (Figs. 7-9): b0 = 3, d1 = 0.88, d2 = 0.3.
# A ROS 2 parameter file: `--ros-args --params-file config/case2_deadzone.yaml`.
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
    input_limit: 0.0            # V; 0 = no valve limit, as in the paper
    disturbance_amplitude: 0.2  # d = 0.2 sin(y1 + y2) cos(t)
    disturbance_frequency: 1.0
    initial_position: 1.0       # y(0) = [1, 0]
    initial_velocity: 0.0
    integration_step: 0.001

controller:
  ros__parameters:
    law: adaptive_nn
    preset: default
    reference: sine            # theta_d = sin(t)
    reference_amplitude: 1.0
    reference_frequency: 1.0
