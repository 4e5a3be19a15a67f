# The gains of case1_valve's own controller (adaptive_inverse over inverse_valve) searched over
# the random dead-zones of Case 1 behind the 12 V valve (docs/tuning.md):
# `tune config/tune/case1_valve.yaml`. The ranges of real_actuator.yaml, with the bound of zeta.
sweep: ../sweeps/random_deadzones_case1_valve.yaml
gains:
  k: {log_uniform: [2.0, 40.0]}              # 1/s, r = k e1 + e2 (7)
  feedback_gain: {log_uniform: [1.0, 100.0]} # K_r (13)
  alpha: {log_uniform: [0.02, 5.0]}          # the robust term's width (22)
  rate_va: {log_uniform: [0.1, 1000.0]}      # NN1's learning rate (14)
  rate_zeta: {log_uniform: [0.01, 1.0]}      # the robust gain's (23)
  zeta_max: {uniform: [0.0, 4.0]}            # the bound of the robust gain zeta (0: none)
trials: 200
draws: 64
certify: 300
objective: cvar_0.9
seed: 1
