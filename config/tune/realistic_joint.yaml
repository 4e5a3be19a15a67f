# The realistic joint's gains (physical_encoder's own controller, over inverse_observer) searched
# over its parameters and dead-zone both drawn (docs/tuning.md), with NN1's output weights bounded
# by projection (va_max) instead of leaked away: `tune config/tune/realistic_joint.yaml`.
sweep: ../sweeps/realistic_joint.yaml
gains:
  k: {log_uniform: [4.0, 40.0]}                   # 1/s, r = k e1 + e2 (7)
  feedback_gain: {log_uniform: [5.0, 200.0]}      # K_r (13)
  alpha: {log_uniform: [0.2, 20.0]}               # the robust term's width (22)
  rate_va: {log_uniform: [10.0, 1000.0]}          # NN1's learning rate (14)
  leak_va: {log_uniform: [1.0e-5, 1.0e-2]}        # I_Va (14)
  va_max: {uniform: [0.0, 20.0]}                  # ||V_a|| bound (0, the file's: none)
  observer_bandwidth: {uniform: [25.0, 90.0]}     # rad/s
trials: 100
draws: 64
certify: 300
objective: cvar_0.9
seed: 1
