# The hierarchical QP peer on the UR5, on the path of ur5_egpm_fuzzy_nn: the end
# effector (DLS-GPM's printed K_P 25, K_D 10), then manipulability, then the URDF's joint
# ranges, then damping, strict priorities on DAQP; the URDF's effort limits, speed limits
# and joint ranges (horizon 0.1 s) as constraints at every level. Exact model.
kind: arm_task_space
description: "Hierarchical QP on the UR5 (exact model)"
duration: 8.0
robot: {urdf: ur5}
objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !JointLimitsSpec {}
controller: !HierarchicalQp
  priorities: strict
  K_P: [25.0, 25.0, 25.0]
  K_D: [10.0, 10.0, 10.0]
  objective_gains: [0.1, 0.1]
  objective_rate: 5.0
  damping_gain: 2.0
  position_horizon: 0.1
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
