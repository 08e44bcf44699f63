# The paper's baseline: DLS model-based controller with classic gradient
# projection on w2, paper gains (seed 000, Sec. IV, Eqs. 32, 33).
kind: mobile_control
description: "DLS model-based controller + GPM on w2, paper gains (seed 000 Sec. IV)"
duration: 20.0
control_period: 0.001
controller: !DlsGpm
  alpha: 0.1
  K_D: [10.0, 10.0, 10.0]
  K_P: [25.0, 25.0, 25.0]
  delta: 0.05
  lambda_max: 0.07
  K_N: 0.0   # the printed law (our null-space term off)
# Integration (ours; the paper does not say): one explicit RK2 step per control
# period. The controller holds τ over the period, so the motion within it is
# smooth; against RK3 at accuracy 1e-8 the task error differs by ~1e-8 m
# (tests/test_mobile_control.py), at 2 instead of 3 derivative evaluations.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
