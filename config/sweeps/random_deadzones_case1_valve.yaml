# The random dead-zones of random_deadzones_case1.yaml (the same seed: the same 1000) on
# Case 1's plant behind the 12 V valve (the study's --random-plants case1_valve),
# under the scenario file's own controller; the bars of docs/actuator_sensor.md for case1_valve.
scenario: case1_valve
controller: file
count: 1000
seed: 1
duration: 20.0
bars: {rms_e1_ss: 2.0e-4, tv_u_ss: 10.0}
parameters:
  deadzone_lower: {uniform: [-5.0, -1.0]}
  deadzone_upper: {uniform: [1.0, 6.0]}
  slope_lower: {uniform: [0.5, 1.5]}
  slope_upper: {uniform: [0.5, 1.5]}
