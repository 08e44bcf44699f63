# The hierarchical QP on the Franka Panda mounted on the platform, on the path of
# mm_panda_dls_gpm: the end effector (K_P 25, K_D 10), then w1 and w2 rows that climb
# their gradients, then damping, strict priorities on DAQP; the Panda's URDF effort,
# speed and joint limits and every wheel's N_i >= 20 N as hard constraints. Exact model.
kind: mobile_control
description: "Hierarchical QP on the Panda mounted on the platform; N_i >= 20 N hard (ours)"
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
controller: !HierarchicalQp
  priorities: strict
  K_P: [25.0, 25.0, 25.0]
  K_D: [10.0, 10.0, 10.0]
  objective_gains: [0.1, 1.0e-4]
  objective_rate: 5.0
  damping_gain: 2.0
  position_horizon: 0.1
  min_support_force: 20.0
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
