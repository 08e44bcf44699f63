# The tipping path of mm_hqp_tipping (A_y 0.3 m, A_z 0.1 m, both at 2π rad/s, a 1 s
# lap, platform asked to stay) under EGPM + fuzzy planner + RANNC (mm_egpm_fuzzy_nn_repeated's gains):
# a wheel lifts off within the first lap (the run stops there); mm_hqp_tipping
# keeps every N_i at or above 20 N on the same path.
kind: mobile_control
description: "EGPM + fuzzy planner + RANNC on the tipping path (ours)"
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
objectives:
  - !ManipulabilitySpec {w1_safe: 0.1}
  - !TipOverSpec {}
controller: !Rannc
  null_space_continuity: procrustes
  planner_weights: [0.5, 0.5]
  planner_distribution: gradient
  self_motion_speed_scale: 0.1
  xddot_sd_filter_time_constant: 0.05
  num_hidden: 200
  Lambda: [2.0, 2.0, 2.0, 2.0, 2.0]
  K_P: [25.0, 25.0, 25.0, 25.0, 25.0]
  K_I: [10.0, 10.0, 10.0, 10.0, 10.0]
  K: [3.0, 3.0, 3.0, 3.0, 3.0]
  gamma: 2000.0
  adaptation: normalised
  sigma: 1.0e-5
  weight_scale: 0.5
  seed: 0
  boundary_layer: 0.5
  inputs: normalised
  velocity_scale: 1.0
  acceleration_scale: 1.0
  adapt: true
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
