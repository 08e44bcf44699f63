# Seed 001's multi-priority resolver and Theorem 1 (the exact model, a fixed) on the Franka Panda, on the path of
# panda_egpm_fuzzy_nn: the end-effector position first, then one damped row per objective
# (manipulability towards 0.2, the URDF's joint ranges towards their middle).
# K (ours): 20 1/s times M_jj at the ready pose, rounded, so the s-loop is four times faster
# than the end-effector task (Lambda 5 1/s); the run's min_loop_margin checks it at 1 kHz.
kind: arm_task_space
description: "Multi-priority, Theorem 1 (the exact model, a fixed), on the Franka Panda"
duration: 8.0
robot: {urdf: panda}
objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !JointLimitsSpec {}
controller: !MultiPriority
  mode: nonlinear
  initial_estimate_scale: 1.0
  K: [10.6, 31.1, 19.7, 19.1, 0.9, 1.1, 0.2]
  Lambda: [5.0, 5.0, 5.0]
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
