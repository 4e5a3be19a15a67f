# The study's random dead-zones (study --random-deadzones) as a sweep: 1000 on Case 1's plant.
# With the same seed, random_deadzones_case2.yaml puts the same 1000 dead-zones on Case 2's.
scenario: case1_deadzone
controller: adaptive_inverse:inverse
count: 1000
seed: 1
duration: 20.0
bars: {rms_e1_ss: 2.0e-4, tv_u_ss: 10.0}     # the study's RANDOM_BARS
parameters:
  deadzone_lower: {uniform: [-5.0, -1.0]}
  deadzone_upper: {uniform: [1.0, 6.0]}
  slope_lower: {uniform: [0.5, 1.5]}
  slope_upper: {uniform: [0.5, 1.5]}
