# The hierarchical QP peer on seed 001's planar arm and circle (the circle,
# q0 and the joint ranges of planar_dls_gpm): task-space inverse dynamics as a
# sequence of QPs (systems.controllers.hierarchical_qp) on DAQP, strict
# priorities: the tip (K_P 25, K_D 10, DLS-GPM's printed gains), then the
# manipulability row, then the joint-limit row, then damping. Ours: effort
# limits of 50 N m per joint (the arm's plant has none; the QP keeps |τ| below
# them), the joints bounded to joint_lower..joint_upper (horizon 0.1 s) and to
# speed_limits.
kind: planar_task_space
description: "Hierarchical QP (tip, then w1, w_joint limits, damping) on the planar arm's circle (ours)"
duration: 8.0
control_period: 0.001
q0: [0.8727, 1.7, -1.6, 0.85]
path: {offset: [0.2, 0.15], radius: 1.0, rate: 0.25}
joint_lower: [-2.5, -2.5, -2.5, -2.5]
joint_upper: [2.5, 2.5, 2.5, 2.5]
speed_limits: [2.0, 2.0, 2.0, 2.0]
objectives:
  - !ManipulabilitySpec {w1_safe: 0.2}
  - !JointLimitsSpec {}
controller: !HierarchicalQp
  priorities: strict
  K_P: [25.0, 25.0]
  K_D: [10.0, 10.0]
  objective_gains: [0.1, 0.1]
  objective_rate: 5.0
  damping_gain: 2.0
  effort_limits: [50.0, 50.0, 50.0, 50.0]
  position_horizon: 0.1
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
