# As mm_egpm_fuzzy_nn_learning (see its comments for every change from the paper),
# on a plant with model error (below). The changes of mm_egpm_fuzzy_nn_learning:
#   planner_distribution gradient: Eq. 18 read with one gain per task, so that
#     q̇_si = k_si ∂w_i/∂qᵀ keeps the gradient's direction (the printed per-joint
#     reading gives sgn(∂w/∂q) times a share of the headroom, which can oppose the
#     objective after the null-space projection).
#   self_motion_speed_scale 0.1: the planner shares a tenth of the speed limits
#     (with the full 10 rad/s on the wheels the first self-motion tips the platform).
#   xddot_sd_filter_time_constant 0.05 s: ẍ_sd, the derivative of the null rows'
#     desired speed, low-pass filtered instead of a raw 1/h difference at 1 kHz.
#   controller.inputs normalised: heading as cos/sin; platform position, wheel angles
#     and x_Ed left out; speeds over their limits; every input of order one (raw
#     wheel angles reach 60 rad and saturate the tanh layer).
#   controller.boundary_layer 0.5 with K = 3 instead of sgn(r) with K = 10: the sign
#     term is a relay, a 500 Hz limit cycle in a discrete loop.
#   Separate gains for the task rows (x, y, z: K_P 200, Λ 12, K_I 300) and the null
#     rows (s1, s2: the paper's K_P 25, Λ 2, K_I 10). The null rows are the light
#     directions of J_E⁻ᵀ M̄ J_E⁻¹ (λ ≈ 0.03–0.2), the task rows are heavy (1–11), so
#     the task rows take eight times the gain within the discrete-time limit
#     2 λ_min/h at 1 kHz (the run's meta.metrics.min_loop_margin stays above 1).
#   controller.gamma 1 (paper 0.01, at which the weights move a few per cent in 20 s).
# Kept from the paper: N_h 200, a_s1 = a_s2 = 0.5, the objectives.
kind: mobile_control
description: "EGPM + fuzzy planner + RANNC (ours, as _learning), plant with 1 kg payload and +20 % arm masses"
duration: 20.0
control_period: 0.001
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
  Lambda: [12.0, 12.0, 12.0, 2.0, 2.0]
  K_P: [200.0, 200.0, 200.0, 25.0, 25.0]
  K_I: [300.0, 300.0, 300.0, 10.0, 10.0]
  K: [3.0, 3.0, 3.0, 3.0, 3.0]
  gamma: 1.0
  weight_scale: 0.05
  seed: 0
  boundary_layer: 0.5
  inputs: normalised
  velocity_scale: 1.0
  acceleration_scale: 1.0
# Model error (ours; the same in mm_dls_gpm_model_error and
# mm_egpm_fuzzy_nn_model_error): the simulated plant carries a 1 kg payload at the
# end effector and arm links 20 % heavier than the robot data. The DLS controller
# keeps its nominal model; RANNC has no model.
model_error:
  payload: {mass: 1.0, offset: [0.0, 0.0, 0.0]}
  link_mass_scale: [1.2, 1.2, 1.2]
# Integration (ours; the paper does not say): one explicit RK2 step per control
# period. The controller holds τ over the period, so the motion within it is
# smooth; against RK3 at accuracy 1e-8 the task error differs by ~1e-8 m
# (tests/test_mobile_control.py), at 2 instead of 3 derivative evaluations.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
