# Seed 000's EGPM + fuzzy self-motion planner + RANNC on the Franka Panda (example-robot-data's
# URDF, fixed base, ready pose), the end effector on a Lissajous figure in the y-z plane
# (A_y 0.15 m at pi/2 rad/s, A_z 0.10 m at pi rad/s) about its start.
# n = 7 joints and 3 position rows leave 4 null directions: manipulability and the
# URDF's joint ranges share them ([2, 2]). Gains (ours): task rows Lambda 10, K_P 200,
# K_I 300, K 3 (no model: gravity is left to the integral and the networks); null rows
# Lambda 2, K_P 5, K_I 2, K 0.5, which keep the discrete-loop margin above 2 at 1 kHz
# (K_P 25 on the null rows put it at 0.41, the wrist's light inertia).
kind: arm_task_space
description: "EGPM + fuzzy planner + RANNC on the Franka Panda"
duration: 8.0
robot: {urdf: panda}
objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !JointLimitsSpec {}
null_directions: [2, 2]
controller: !Rannc
  planner_weights: [0.5, 0.5]
  planner_distribution: gradient
  self_motion_speed_scale: 0.25
  xddot_sd_filter_time_constant: 0.05
  Lambda: [10, 10, 10, 2, 2, 2, 2]
  K_P: [200, 200, 200, 5, 5, 5, 5]
  K_I: [300, 300, 300, 2, 2, 2, 2]
  K: [3, 3, 3, 0.5, 0.5, 0.5, 0.5]
  gamma: 1.0
  boundary_layer: 0.5
  inputs: normalised
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
