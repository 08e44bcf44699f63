# The DLS model-based controller with classic gradient projection on w2
# (seed 000, Eqs. 32, 33) on the Franka Panda mounted on the reference
# platform (issue #30).
kind: mobile_control
description: "DLS model-based controller + GPM on w2, on the Panda mounted on the platform"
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
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !TipOverSpec {}
controller: !DlsGpm
  # Ours: α scaled to the Panda (|∂w2/∂q| ~ 10³–10⁴ N²/rad, so α ∂w2/∂q ≲ 1 rad/s;
  # the paper's 0.1 lifts the castor at t = 0) and the null-space velocity term on
  # (K_N = 10, the spec's value: with K_N = 0 and the paper's α the 6-dimensional
  # null space diverges, the right wheel lifting off at 0.074 s).
  alpha: 0.0001
  K_D: [10.0, 10.0, 10.0]
  K_P: [25.0, 25.0, 25.0]
  delta: 0.05
  lambda_max: 0.07
  K_N: 10.0
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
