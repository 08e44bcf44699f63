# Seed 000's baseline on seed 001's planar arm: the DLS model-based controller with
# classic gradient projection (Eqs. 32, 33) on the paper's circle (seed 001 Sec. V),
# the GPM climbing the manipulability w1 (the arm has no support forces, so no w2).
# Gains: seed 000's printed K_D 10, K_P 25 on the two rows of the tip position,
# delta 0.05, lambda_max 0.07, alpha 0.1 (w1 is about 0.4, its gradient below 1 per rad).
kind: planar_task_space
description: "DLS model-based controller + GPM on w1, on the planar arm's circle (seed 000 on seed 001)"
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
controller: !DlsGpm
  alpha: 0.1
  K_D: [10.0, 10.0]
  K_P: [25.0, 25.0]
  delta: 0.05
  lambda_max: 0.07
  K_N: 0.0   # the printed law (our null-space term off)
  objective: manipulability
# One explicit RK2 step per control period, as the mobile scenarios.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
