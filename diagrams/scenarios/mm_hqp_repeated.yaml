# The hierarchical QP on seed 000's repeated path (mm_egpm_fuzzy_nn_repeated's
# path: a 4 s lap, six laps, platform asked to stay), gains as mm_hqp: the end
# effector (K_P 25, K_D 10), then w1, then w2 as gradient-climbing rows, then
# damping; N_i >= 20 N as a hard constraint on the controller's model (the
# nominal robot: an unmodelled payload, as in seed000_repeated_payload, is
# model error for it as for the others). No integral action: a payload leaves
# a steady error.
kind: mobile_control
description: "Hierarchical QP on the repeated path, N_i >= 20 N hard (ours)"
duration: 24.0
control_period: 0.001
lap_period: 4.0
path:
  start: [0.95, 0.0, 0.60]
  speed: 0.0
  amplitude_y: 0.1
  rate_y: 1.5707963267948966
  amplitude_z: 0.05
  rate_z: 3.141592653589793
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
