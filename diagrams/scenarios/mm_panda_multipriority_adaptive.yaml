# Seed 001's multi-priority resolver and controller (Theorem 2) on the Franka
# Panda mounted on the reference platform (issue #30): tasks the end-effector
# position, then tip-over w2, manipulability w1 and the joint limits, one row each.
kind: mobile_control
description: "Multi-priority resolver + adaptive controller (seed 001 Theorem 2) on the Panda mounted on the platform"
duration: 10.0
control_period: 0.001
robot:
  arm: {urdf: panda}
  arm_mount: {xyz: [-0.10, 0.0, 0.35], rpy: [0.0, 0.0, 0.0]}
  q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
path:
  start: [0.20702, 0.0, 0.83687]
  speed: 0.05
  amplitude_y: 0.2
  rate_y: 0.3141592653589793
  amplitude_z: 0.05
  rate_z: 0.6283185307179586
objectives:
  - !TipOverSpec {}
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !JointLimitsSpec {}
controller: !MultiPriority
  mode: adaptive
  resolver: recursive
  initial_estimate_scale: 0.5
  # K_j ≈ 20 s⁻¹ · M̄_jj(ζ(0)), rounded up (the wrist's at least 0.2).
  K: [6.5, 6.5, 10.5, 31.0, 19.5, 19.0, 1.0, 1.1, 0.2]
  k1: 1.0
  gamma: 1.0
  Lambda: [5.0, 5.0, 5.0]
  objective_rows:
    tip_over: {gain: 0.2, target: 0.0, damping: 300.0}
    manipulability: {gain: 1.0, target: 0.2, damping: 0.05}
    joint_limits: {gain: 1.0, target: 0.0, damping: 0.05}
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
