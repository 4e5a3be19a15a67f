# The realistic joint (physical_encoder: the valve, the 16-bit encoder one period late, the
# observer) under the scenario file's own controller, its joint drawn as real_actuator.yaml draws
# it (inertia, damping, lever radius and k0 each scaled by a uniform factor in [0.7, 1.3]) and its
# dead-zone as the random dead-zone sets draw it; the bars of docs/actuator_sensor.md for
# physical_encoder.
scenario: physical_encoder
controller: file
count: 1000
seed: 1
duration: 20.0
bars: {rms_e1_ss: 1.0e-3, tv_u_ss: 20.0}
parameters:
  inertia: {scale_uniform: [0.7, 1.3]}
  damping: {scale_uniform: [0.7, 1.3]}
  radius: {scale_uniform: [0.7, 1.3]}
  k0: {scale_uniform: [0.7, 1.3]}
  deadzone_lower: {uniform: [-5.0, -1.0]}
  deadzone_upper: {uniform: [1.0, 6.0]}
  slope_lower: {uniform: [0.5, 1.5]}
  slope_upper: {uniform: [0.5, 1.5]}
