# The tipping path (ours): the repeated path's start with a larger, faster
# sideways swing (A_y 0.3 m at 2π rad/s, A_z 0.1 m at 2π rad/s: a 1 s lap,
# platform asked to stay). Under the paper's methods the castor lifts off
# within the first lap (mm_egpm_fuzzy_nn_tipping, mm_dls_gpm_tipping, same
# path); the hierarchical QP keeps every wheel's normal force at or above
# min_support_force (20 N) at every control step as a hard constraint, and
# tracks as well as that constraint and the effort limits allow. The model is
# exact (no payload): the constraint is on the controller's model.
kind: mobile_control
description: "Hierarchical QP on the tipping path: N_i >= 20 N hard (ours)"
duration: 4.0
control_period: 0.001
lap_period: 1.0
path:
  start: [0.95, 0.0, 0.60]
  speed: 0.0
  amplitude_y: 0.3
  rate_y: 6.283185307179586
  amplitude_z: 0.1
  rate_z: 6.283185307179586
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
