# The realistic joint's gains refined (physical_encoder's own controller, over inverse_observer),
# over its parameters and dead-zone both drawn: `tune config/tune/realistic_joint_local.yaml`. A
# local search after realistic_joint.yaml's: each range about x/÷ 2 around that tune's best (trial
# 146, 92.7 % certified), with the dead-zone inverse's own gains searched too. It gave
# physical_encoder.yaml's gains (trial 164 of 165, run from the first tune's gains as its trial 0:
# docs/actuator_sensor.md §12).
sweep: ../sweeps/realistic_joint.yaml
gains:
  k: {log_uniform: [4.4, 17.6]}                   # 1/s, r = k e1 + e2 (7)
  feedback_gain: {log_uniform: [12.0, 48.0]}      # K_r (13)
  alpha: {log_uniform: [0.78, 3.1]}               # the robust term's width (22)
  rate_va: {log_uniform: [200.0, 800.0]}          # NN1's learning rate (14)
  rate_zeta: {log_uniform: [0.12, 0.48]}          # the robust gain's (23)
  va_max: {uniform: [0.9, 2.9]}                   # ||V_a|| bound
  zeta_max: {uniform: [0.8, 2.4]}                 # the bound of zeta
  observer_bandwidth: {uniform: [45.0, 88.0]}     # rad/s
  rate_breakpoint: {log_uniform: [400.0, 2500.0]} # the inverse's breakpoints' rate
  rate_slope: {log_uniform: [0.3, 3.0]}           # its slopes'
  inverse_normalization: {log_uniform: [0.004, 0.025]}  # rad/s: its update's normalization
  branch_filter: {log_uniform: [0.03, 0.33]}      # s: the branch choice's low-pass
  inverse_smoothing: {log_uniform: [0.02, 0.125]} # V: the smooth switch's width
trials: 165
draws: 64
certify: 300
objective: cvar_0.9
seed: 1
