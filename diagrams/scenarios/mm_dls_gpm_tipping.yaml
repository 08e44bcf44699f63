# The tipping path of mm_hqp_tipping (A_y 0.3 m, A_z 0.1 m, both at 2π rad/s, a 1 s
# lap, platform asked to stay) under DLS-GPM with K_I at RANNC's bandwidth (mm_dls_gpm_repeated's gains):
# a wheel lifts off within the first lap (the run stops there); mm_hqp_tipping
# keeps every N_i at or above 20 N on the same path.
kind: mobile_control
description: "DLS-GPM with K_I at RANNC's bandwidth on the tipping path (ours)"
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
controller: !DlsGpm
  alpha: 0.001  # ours: the paper's 0.1 asks for tens of rad/s with w2 in N^2
  K_D: [27.0, 27.0, 27.0]
  K_P: [60.0, 60.0, 60.0]
  K_I: [20.0, 20.0, 20.0]
  delta: 0.05
  lambda_max: 0.07
  K_N: 10.0  # ours: (I - J#J) K_N (qdot_dls - qdot) steers the self-motion
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
