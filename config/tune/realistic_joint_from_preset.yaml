# The realistic joint's gains in one search from its preset: adaptive_inverse over
# inverse_observer on physical_encoder (the observer, the valve's limit and the encoder's settings
# of the scenario file), over its parameters and dead-zone both drawn (docs/tuning.md):
# `tune config/tune/realistic_joint_from_preset.yaml`. Every gain the two tunes that gave
# physical_encoder.yaml's gains searched (realistic_joint.yaml, then realistic_joint_local.yaml),
# in the first one's wide ranges, with the leaks searched too (the preset leaks; the file does not).
sweep: ../sweeps/realistic_joint.yaml
controller: adaptive_inverse:inverse_observer
gains:
  k: {log_uniform: [4.0, 40.0]}                   # 1/s, r = k e1 + e2 (7)
  feedback_gain: {log_uniform: [5.0, 200.0]}      # K_r (13)
  alpha: {log_uniform: [0.1, 20.0]}               # the robust term's width (22)
  rate_va: {log_uniform: [0.5, 1000.0]}           # NN1's learning rate (14)
  rate_zeta: {log_uniform: [0.01, 1.0]}           # the robust gain's (23)
  leak_va: {uniform: [0.0, 0.01]}                 # I_Va of (14)
  leak_zeta: {uniform: [0.0, 0.02]}               # I_zeta of (23)
  va_max: {uniform: [0.0, 10.0]}                  # ||V_a|| bound (0: none)
  zeta_max: {uniform: [0.0, 3.0]}                 # the bound of zeta (0: none)
  observer_bandwidth: {uniform: [25.0, 90.0]}     # rad/s
  rate_breakpoint: {log_uniform: [100.0, 5000.0]} # the inverse's breakpoints' rate
  rate_slope: {log_uniform: [0.1, 10.0]}          # its slopes'
  inverse_normalization: {log_uniform: [0.002, 0.05]}  # rad/s: its update's normalization
  branch_filter: {log_uniform: [0.02, 0.5]}       # s: the branch choice's low-pass
  inverse_smoothing: {log_uniform: [0.01, 0.25]}  # V: the smooth switch's width
trials: 400
draws: 64
certify: 300
objective: cvar_0.9
seed: 1
