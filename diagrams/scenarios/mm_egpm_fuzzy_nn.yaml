# EGPM (w1 singularity, w2 tip-over, one null direction each) + fuzzy self-motion
# planner + RANNC, paper gains (seed 000, Sec. IV, Figs. 4, 5).
kind: mobile_control
description: "EGPM + fuzzy planner + RANNC, paper gains (seed 000 Sec. IV)"
duration: 20.0
control_period: 0.001
objectives:
  - !ManipulabilitySpec {w1_safe: 0.1}   # ours: u1 = min(w1 / w1_safe, 1); w1(0) = 0.059
  - !TipOverSpec {}
controller: !Rannc
  null_space_continuity: procrustes
  planner_weights: [0.5, 0.5]
  # The printed forms (the defaults, spelled out): Eq. 18 per joint, ẍ_sd the raw
  # backward difference, raw network inputs, sgn(r).
  planner_distribution: per_joint
  xddot_sd_filter_time_constant: 0.0
  num_hidden: 200
  Lambda: [2.0, 2.0, 2.0, 2.0, 2.0]
  K_P: [25.0, 25.0, 25.0, 25.0, 25.0]
  K_I: [10.0, 10.0, 10.0, 10.0, 10.0]
  K: [10.0, 10.0, 10.0, 10.0, 10.0]
  gamma: 0.01
  weight_scale: 0.05
  seed: 0
  inputs: paper
  boundary_layer: 0.0
# Integration (ours; the paper does not say): one explicit RK2 step per control
# period. The controller holds τ over the period, so the motion within it is
# smooth; against RK3 at accuracy 1e-8 the task error differs by ~1e-8 m
# (tests/test_mobile_control.py), at 2 instead of 3 derivative evaluations.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
