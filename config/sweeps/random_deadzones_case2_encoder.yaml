# The random dead-zones of random_deadzones_case1.yaml (the same seed: the same 1000) on
# Case 2's plant read by the 16-bit encoder, one period late, no velocity sensor,
# under the scenario file's own controller; the bars of docs/actuator_sensor.md for case2_encoder.
scenario: case2_encoder
controller: file
count: 1000
seed: 1
duration: 20.0
bars: {rms_e1_ss: 3.0e-4, tv_u_ss: 20.0}
parameters:
  deadzone_lower: {uniform: [-5.0, -1.0]}
  deadzone_upper: {uniform: [1.0, 6.0]}
  slope_lower: {uniform: [0.5, 1.5]}
  slope_upper: {uniform: [0.5, 1.5]}
