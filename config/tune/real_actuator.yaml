# The gains of physical_inverse's controller (adaptive_inverse over inverse_valve) searched over
# real_actuator's random physical joints (docs/tuning.md): `tune config/tune/real_actuator.yaml`.
# It gave physical_inverse.yaml's gains (trial 193, run when the set's controller was the preset
# itself, so that its trial 0 was the preset's gains; trial 0 is now the file's).
sweep: ../sweeps/real_actuator.yaml
gains:
  k: {log_uniform: [2.0, 40.0]}              # 1/s, r = k e1 + e2 (7)
  feedback_gain: {log_uniform: [1.0, 100.0]} # K_r (13)
  alpha: {log_uniform: [0.02, 5.0]}          # the robust term's width (22)
  rate_va: {log_uniform: [0.1, 1000.0]}      # NN1's learning rate (14)
  rate_zeta: {log_uniform: [0.01, 1.0]}      # the robust gain's (23)
trials: 200
draws: 64
certify: 300
objective: cvar_0.9
seed: 1
