# The hierarchical QP peer on the mobile manipulator, on the paper's path
# (seed 000 Sec. IV, as mm_egpm_fuzzy_nn and mm_dls_gpm): the end effector
# (K_P 25, K_D 10, DLS-GPM's printed gains), then w1 (manipulability), then
# w2 (tip-over) as rows that climb their gradients, then damping; under the
# effort, speed and joint limits of the robot and, as a hard constraint,
# every wheel's normal force N_i ≥ 20 N (affine in q̈ at the state, from the
# constrained dynamics the plant uses: systems.objectives.support_force_map).
kind: mobile_control
description: "Hierarchical QP: end effector, w1, w2 rows, damping; N_i >= 20 N hard (ours)"
duration: 20.0
control_period: 0.001
controller: !HierarchicalQp
  priorities: strict
  K_P: [25.0, 25.0, 25.0]
  K_D: [10.0, 10.0, 10.0]
  # α_i: w1 is about 0.1 (gradient below 1 per rad); w2 is in N², its
  # gradient reaches 1e3 N²/rad, so 1e-4 asks for 0.1 rad/s there.
  objective_gains: [0.1, 1.0e-4]
  objective_rate: 5.0
  damping_gain: 2.0
  position_horizon: 0.1
  min_support_force: 20.0
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
