# Seed 000's DLS-GPM baseline on the UR5 (exact model: computed torque with the
# nominal URDF, so its tracking is not comparable with RANNC's, which has none), the
# gradient projection climbing the URDF's joint-range objective, on the path of
# ur5_egpm_fuzzy_nn. Gains: the paper's K_D, K_P; alpha 1 (ours).
kind: arm_task_space
description: "DLS-GPM on the UR5 (exact model)"
duration: 8.0
robot: {urdf: ur5}
objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !JointLimitsSpec {}
controller: !DlsGpm
  objective: joint_limits
  alpha: 1.0
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
