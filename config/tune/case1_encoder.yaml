# The gains of case1_encoder's own controller (adaptive_inverse over inverse_observer) searched
# over the random dead-zones of Case 1 with the 16-bit encoder one period late (docs/tuning.md):
# `tune config/tune/case1_encoder.yaml`. It gave case1_encoder.yaml's gains (trial 183, run on
# the file's former gains with the preset's leaks; the file then set leak_va and leak_zeta to 0:
# docs/actuator_sensor.md §12). Its ranges hold the normalized joint's gains (the realistic
# joint's file does not: alpha 0.12 and rate_va 0.9 lie below its ranges), so it is also the
# template of a normalized joint's `identify --tune` (docs/identification.md).
sweep: ../sweeps/random_deadzones_case1_encoder.yaml
gains:
  k: {log_uniform: [3.0, 24.0]}                   # 1/s, r = k e1 + e2 (7)
  feedback_gain: {log_uniform: [2.0, 50.0]}       # K_r (13)
  alpha: {log_uniform: [0.03, 1.0]}               # the robust term's width (22)
  rate_va: {log_uniform: [0.1, 20.0]}             # NN1's learning rate (14)
  rate_zeta: {log_uniform: [0.01, 1.0]}           # the robust gain's (23)
  branch_filter: {log_uniform: [0.05, 0.5]}       # s: the low-pass that picks the inverse's branch
  observer_bandwidth: {uniform: [25.0, 60.0]}     # rad/s
  zeta_max: {uniform: [0.0, 4.0]}                 # the bound of the robust gain zeta (0: none)
trials: 200
draws: 64
certify: 300
objective: cvar_0.9
seed: 1
