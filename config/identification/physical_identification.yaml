# The identification experiment on a physical joint (docs/identification.md): the realistic joint
# of physical_encoder.yaml (12 V valve, the dead-zone, 16-bit encoder one period late) under its
# stabilizing law, following the multisine of case1_identification.yaml (four components, 0.6 to
# 5.3 rad/s): the command crosses the dead-zone often on both sides within the valve's 12 V.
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
    initial_position: 0.0       # at rest at the multisine's start
    initial_velocity: 0.0
    integration_step: 0.001
    position_resolution: 9.587379924285257e-05   # rad: 16-bit encoder, 2 pi / 65536
    measurement_delay: 1        # control periods
    velocity_measured: false    # joint_states carries no velocity

controller:
  ros__parameters:
    law: adaptive_inverse
    preset: inverse_observer    # the inverse preset with leak_zeta 0.01, branch_filter 0.2 s
    # over the preset, chosen by a random search (docs/actuator_sensor.md §8):
    alpha: 2.5                  # robust gain zeta p^2 / alpha about 20x below the preset's
    rate_va: 300.0              # NN1 learns the joint's dynamics instead
    leak_va: 0.001
    feedback_gain: 40.0         # K_r
    k: 16.0
    branch_filter: 0.1          # s
    command_limit: 12.0         # V: the valve's range (input_limit), known to the controller
    inverse_update_margin: 0.02 # adaptive_inverse: learn only where the branch is clear
    zeta_max: 0.7               # prior bound of zeta
    velocity_source: observer
    observer_bandwidth: 55.0    # rad/s
    observer_input_gain: 1.0    # rad/s^2/V: nominal b_n, at or below the loop's b0 m q
    observer_deadband: 4.79e-05 # rad: half a count
    observer_delay: 1           # the known measurement delay, control periods
    observer_inverse_from_intended: true  # adaptive_inverse learns from an observer without D_hat
    reference: multisine
    multisine_amplitudes: [0.4, 0.3, 0.2, 0.1]
    multisine_frequencies: [0.6, 1.7, 3.1, 5.3]
    reference_offset: 0.0
