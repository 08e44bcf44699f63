# Seed 001's multi-priority resolver and Theorem 2 (a(0) = 0.5 a, estimated online with the tree regressor in base parameters, Gamma = gamma I) on the UR5, on the path of
# ur5_egpm_fuzzy_nn: the end-effector position first, then one damped row per objective
# (manipulability towards 0.2, the URDF's joint ranges towards their middle).
# K (ours): 20 1/s times M_jj at the ready pose, rounded, so the s-loop is four times faster
# than the end-effector task (Lambda 5 1/s); the run's min_loop_margin checks it at 1 kHz.
kind: arm_task_space
description: "Multi-priority, Theorem 2 (a(0) = 0.5 a, estimated online with the tree regressor in base parameters, Gamma = gamma I), on the UR5"
duration: 8.0
robot: {urdf: ur5}
objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !JointLimitsSpec {}
controller: !MultiPriority
  mode: adaptive
  initial_estimate_scale: 0.5
  gamma: 1.0
  K: [20.9, 52.4, 17.0, 4.8, 5.1, 0.4]
  Lambda: [5.0, 5.0, 5.0]
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
