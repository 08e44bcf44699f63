# Seed 000's EGPM + fuzzy self-motion planner + RANNC on seed 001's planar arm, on the
# paper's circle (seed 001 Sec. V). With 4 joints and the 2-row tip position EGPM has
# two null directions: manipulability w1 and the joint-limit objective.
# Choices (ours), as in mm_egpm_fuzzy_nn_learning where they carry over:
#   planner_distribution gradient, self_motion_speed_scale 0.25 of the 2 rad/s limits,
#   xddot_sd_filter_time_constant 0.05 s, normalised network inputs (joint angles as
#   they are, speeds over their limits), gamma 1, boundary layer 0.5 with K = 3.
#   Task rows (x, y): Lambda 5, K_P 50, K_I 50; null rows (s1, s2): the paper's Lambda 2,
#   K_P 25, K_I 10. Effective gains K_P + K/phi = 56 and 31 against the discrete-loop
#   bound 2 lambda_min(J_E^-T M J_E^-1)/h = 329 at t = 0 (1 kHz): the run's
#   meta.metrics.min_loop_margin stays near 10. (Lambda 10, K_P 100 on the task rows
#   tracks to 0.16 mm late RMS instead of 0.66 mm, but kicks 95 N m at t = 0 on the
#   9.7 cm initial error.)
kind: planar_task_space
description: "EGPM + fuzzy planner + RANNC on the planar arm's circle (seed 000 on seed 001)"
duration: 8.0
control_period: 0.001
q0: [0.8727, 1.7, -1.6, 0.85]
path: {offset: [0.2, 0.15], radius: 1.0, rate: 0.25}
# Joint ranges of the joint-limit objective and the speed limits (ours: the arm has none).
joint_lower: [-2.5, -2.5, -2.5, -2.5]
joint_upper: [2.5, 2.5, 2.5, 2.5]
speed_limits: [2.0, 2.0, 2.0, 2.0]
objectives:
  - !ManipulabilitySpec {w1_safe: 0.2}
  - !JointLimitsSpec {}
controller: !Rannc
  null_space_continuity: procrustes
  planner_weights: [0.5, 0.5]
  planner_distribution: gradient
  self_motion_speed_scale: 0.25
  xddot_sd_filter_time_constant: 0.05
  num_hidden: 200
  Lambda: [5.0, 5.0, 2.0, 2.0]
  K_P: [50.0, 50.0, 25.0, 25.0]
  K_I: [50.0, 50.0, 10.0, 10.0]
  K: [3.0, 3.0, 3.0, 3.0]
  gamma: 1.0
  weight_scale: 0.05
  seed: 0
  boundary_layer: 0.5
  inputs: normalised
# One explicit RK2 step per control period, as the mobile scenarios.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
