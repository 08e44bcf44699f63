# The baseline, tuned for this robot (ours): the printed law drifts in the null
# space and alpha = 0.1 is far too large for w2 in N^2 (see README).
kind: mobile_control
description: "DLS-GPM baseline with our null-space term K_N = 10 and alpha = 0.001 (tuned)"
duration: 20.0
control_period: 0.001
controller: !DlsGpm
  alpha: 0.001  # ours: the paper's 0.1 asks for tens of rad/s with w2 in N^2
  K_D: [10.0, 10.0, 10.0]
  K_P: [25.0, 25.0, 25.0]
  delta: 0.05
  lambda_max: 0.07
  K_N: 10.0  # ours: (I - J#J) K_N (qdot_dls - qdot) steers the self-motion
# Integration (ours; the paper does not say): one explicit RK2 step per control
# period. The controller holds τ over the period, so the motion within it is
# smooth; against RK3 at accuracy 1e-8 the task error differs by ~1e-8 m
# (tests/test_mobile_control.py), at 2 instead of 3 derivative evaluations.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
