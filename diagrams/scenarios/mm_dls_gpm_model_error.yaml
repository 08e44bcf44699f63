# As mm_dls_gpm_tuned (the baseline with our null-space term), on a plant with
# model error (below): the controller's model is the nominal robot data.
kind: mobile_control
description: "DLS-GPM baseline (as _tuned), nominal model, plant with 1 kg payload and +20 % arm masses"
duration: 20.0
control_period: 0.001
controller: !DlsGpm
  alpha: 0.001  # ours: the paper's 0.1 asks for tens of rad/s with w2 in N^2
  K_D: [10.0, 10.0, 10.0]
  K_P: [25.0, 25.0, 25.0]
  delta: 0.05
  lambda_max: 0.07
  K_N: 10.0  # ours: (I - J#J) K_N (qdot_dls - qdot) steers the self-motion
# Model error (ours; the same in mm_dls_gpm_model_error and
# mm_egpm_fuzzy_nn_model_error): the simulated plant carries a 1 kg payload at the
# end effector and arm links 20 % heavier than the robot data. The DLS controller
# keeps its nominal model; RANNC has no model.
model_error:
  payload: {mass: 1.0, offset: [0.0, 0.0, 0.0]}
  link_mass_scale: [1.2, 1.2, 1.2]
# Integration (ours; the paper does not say): one explicit RK2 step per control
# period. The controller holds τ over the period, so the motion within it is
# smooth; against RK3 at accuracy 1e-8 the task error differs by ~1e-8 m
# (tests/test_mobile_control.py), at 2 instead of 3 derivative evaluations.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
