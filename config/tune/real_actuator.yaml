# The gains of physical_inverse's controller (adaptive_inverse over inverse_valve) searched over
# real_actuator's random physical joints (docs/tuning.md): `tune config/tune/real_actuator.yaml`.
# It starts from the preset (trial 0: inverse_valve's gains over the scenario file's other
# values, the valve's limit among them) and gave physical_inverse.yaml's gains.
sweep: ../sweeps/real_actuator.yaml
controller: adaptive_inverse:inverse_valve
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
