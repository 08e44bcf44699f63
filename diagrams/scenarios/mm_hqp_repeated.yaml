# The hierarchical QP on seed 000's repeated path (mm_egpm_fuzzy_nn_repeated's
# path: a 4 s lap, six laps, platform asked to stay): the end effector with
# mm_dls_gpm_repeated's gains (an integral term at RANNC's bandwidth:
# K_D 27, K_P 60, K_I 20, matched_bandwidth_gains; conditional integration),
# then w1, then w2 as gradient-climbing rows, then damping; N_i >= 20 N as a
# hard constraint on the controller's model (the nominal robot: an unmodelled
# payload, as in seed000_repeated_payload, is model error for it as for the
# others, and the constraint bounds the model's N, not the plant's).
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
  K_P: [60.0, 60.0, 60.0]
  K_D: [27.0, 27.0, 27.0]
  K_I: [20.0, 20.0, 20.0]
  objective_gains: [0.1, 1.0e-4]
  objective_rate: 5.0
  damping_gain: 2.0
  position_horizon: 0.1
  min_support_force: 20.0
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
