# EGPM + fuzzy self-motion planner + RANNC (seed 000, Sec. IV) on the Franka
# Panda mounted on the reference platform (issue #30): six of its joints
# (ζ ∈ R¹¹, q̇ ∈ R⁸), five null directions shared by three objectives (2, 2, 1).
kind: mobile_control
description: "EGPM + fuzzy planner + RANNC on the Panda mounted on the platform"
duration: 10.0
control_period: 0.001
robot:
  # Ours: the flange joint panda_joint7 locked at its ready position. It does not move
  # the TCP (on its axis) and its inertia is 1/150 of the others' (M̄_99 = 0.0067 kg m²
  # at q0): with it, the discrete loop Λ_E ṙ = −K r held over h = 1 ms is stable only
  # for gains below 2 λ_min(Λ_E)/h ≈ 13, and the paper's K_P = 25 with the sign
  # term K = 10 lifts the right wheel off within 6 ms.
  arm:
    urdf: panda
    joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5,
             panda_joint6]
    locked: {panda_joint7: 0.785, panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
  arm_mount: {xyz: [-0.10, 0.0, 0.35], rpy: [0.0, 0.0, 0.0]}
  # The Panda's ready pose; the path starts at its end effector there.
  q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571]
path:
  start: [0.20702, 0.0, 0.83687]
  speed: 0.05
  amplitude_y: 0.2
  rate_y: 0.3141592653589793
  amplitude_z: 0.05
  rate_z: 0.6283185307179586
objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}   # w1(q0) = 0.083
  - !TipOverSpec {}
  - !JointLimitsSpec {}
controller: !Rannc
  planner_weights: [0.4, 0.3, 0.3]
  self_motion_speed_scale: 0.2
  num_hidden: 50
  # Ours: RANNC has no model, and the Panda's elbow carries 22 N m of gravity at q0;
  # with the paper's Λ = 2, K_P = 25, K_I = 10 the arm sags 0.5 m within 1 s. On the
  # end-effector rows x, y, z: Λ = 5, K_P = K_I = 50; on the five null rows the paper's
  # Λ, K_P, K_I (with 50 there too, the null rows' integrals wind up, wrist joints 5
  # and 6 saturate at 12 N m from 3.4 s, and the right wheel lifts off at 4.33 s).
  # A boundary layer φ = 0.5 on K = 0.5 in place of sgn: the discrete loop's margin
  # stays above 1 (1.40 over the run) with the flange locked.
  Lambda: [5.0, 5.0, 5.0, 2.0, 2.0, 2.0, 2.0, 2.0]
  K_P: [50.0, 50.0, 50.0, 25.0, 25.0, 25.0, 25.0, 25.0]
  K_I: [50.0, 50.0, 50.0, 10.0, 10.0, 10.0, 10.0, 10.0]
  K: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
  boundary_layer: 0.5
  gamma: 0.01
  weight_scale: 0.05
  seed: 0
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
