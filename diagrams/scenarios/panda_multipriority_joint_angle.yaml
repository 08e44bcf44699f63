# Seed 001's multi-priority resolver with a joint-angle task, as on the paper's planar
# arm, on the Franka Panda: the end effector on the path of panda_egpm_fuzzy_nn first,
# then manipulability (towards 0.2), then the elbow panda_joint4 from its ready -2.356 rad
# to -1.9 rad (Lambda 1 1/s), each row damped (lambda 0.05; with 0.001 the rows' near-
# exact projectors let the arm diverge at about 1.4 s), Theorem 1 (exact model).
kind: arm_task_space
description: "Multi-priority with a joint-angle task (elbow to -1.9 rad) on the Franka Panda"
duration: 8.0
robot: {urdf: panda}
objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !JointAngleSpec {joint: 4}
controller: !MultiPriority
  mode: nonlinear
  K: [10.6, 31.1, 19.7, 19.1, 0.9, 1.1, 0.2]
  Lambda: [5.0, 5.0, 5.0]
  objective_rows:
    manipulability: {gain: 1.0, target: 0.2, damping: 0.05}
    joint_angle: {gain: 1.0, target: -1.9, damping: 0.05}
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
