# The study's random physical joints (study --random-joints) as a sweep: inertia, damping,
# lever radius and k0 each scaled by a uniform factor in [0.7, 1.3], behind the 12 V valve, under
# physical_inverse.yaml's controller (adaptive_inverse, its gains tuned over these joints by
# config/tune/real_actuator.yaml; the preset it was tuned from, adaptive_inverse:inverse_valve on
# physical.yaml, passed 86.2 % of these 1000).
scenario: physical_inverse
controller: file
count: 1000
seed: 1
duration: 20.0
bars: {rms_e1_ss: 2.0e-4, tv_u_ss: 10.0}     # docs/actuator_sensor.md, random joints
parameters:
  inertia: {scale_uniform: [0.7, 1.3]}
  damping: {scale_uniform: [0.7, 1.3]}
  radius: {scale_uniform: [0.7, 1.3]}
  k0: {scale_uniform: [0.7, 1.3]}
