# The realistic joint with its parameters and its dead-zone both drawn: physical_encoder (the
# physical pair behind the 12 V valve, the 16-bit encoder one period late, no velocity sensor)
# with inertia, damping, lever radius and k0 each x U[0.7, 1.3] (as real_actuator.yaml) and the
# breakpoints and slopes drawn as the random dead-zone sets draw them; the scenario file's own
# controller; the realistic joint's bars (docs/actuator_sensor.md).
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
