# The identification experiment on a normalized joint (docs/identification.md): Case 1 with the
# dead-zone read by the 16-bit encoder one period late, under the stabilizing law of
# case1_encoder.yaml, following a multisine of four components (0.6 to 5.3 rad/s, 1 rad peak):
# its command crosses the dead-zone several times a second on both sides, within the valve's
# range. Record 20 s of it (sil ... --record, or record beside the real joint) and identify it.
/**:
  ros__parameters:
    control_rate: 1000.0

plant:
  ros__parameters:
    model: normalized
    b0: 2.0
    d1: 0.1
    d2: 0.65
    deadzone_lower: -3.0
    deadzone_upper: 4.0
    slope_lower: 1.0
    slope_upper: 1.0
    input_limit: 0.0
    disturbance_amplitude: 0.2
    disturbance_frequency: 1.0
    initial_position: 0.0       # at rest at the multisine's start
    initial_velocity: 0.0
    integration_step: 0.001
    position_resolution: 9.587379924285257e-05   # rad: 16-bit encoder, 2 pi / 65536
    measurement_delay: 1
    velocity_measured: false

controller:
  ros__parameters:
    law: adaptive_inverse
    preset: inverse_observer
    inverse_update_margin: 0.02
    velocity_source: observer
    observer_bandwidth: 40.0
    observer_input_gain: 1.0
    observer_deadband: 4.79e-05
    observer_delay: 1
    reference: multisine
    multisine_amplitudes: [0.4, 0.3, 0.2, 0.1]
    multisine_frequencies: [0.6, 1.7, 3.1, 5.3]
    reference_offset: 0.0
