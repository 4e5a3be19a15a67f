# The realistic joint's gains (physical_encoder's own controller, over inverse_observer) searched
# over its parameters and dead-zone both drawn (docs/tuning.md), with NN1's output weights and the
# robust gain bounded by projection (va_max, zeta_max) instead of leaked away:
# `tune config/tune/realistic_joint.yaml`. Its best (trial 146, run on the file's former gains with
# leak_va and leak_zeta already 0) was refined by realistic_joint_local.yaml into
# physical_encoder.yaml's gains (docs/actuator_sensor.md §12).
sweep: ../sweeps/realistic_joint.yaml
gains:
  k: {log_uniform: [4.0, 40.0]}                   # 1/s, r = k e1 + e2 (7)
  feedback_gain: {log_uniform: [5.0, 200.0]}      # K_r (13)
  alpha: {log_uniform: [0.2, 20.0]}               # the robust term's width (22)
  rate_va: {log_uniform: [10.0, 1000.0]}          # NN1's learning rate (14)
  rate_zeta: {log_uniform: [0.01, 1.0]}           # the robust gain's (23)
  va_max: {uniform: [0.0, 10.0]}                  # ||V_a|| bound (0: none)
  zeta_max: {uniform: [0.0, 3.0]}                 # the bound of zeta (0: none)
  observer_bandwidth: {uniform: [25.0, 90.0]}     # rad/s
trials: 150
draws: 64
certify: 300
objective: cvar_0.9
seed: 1
