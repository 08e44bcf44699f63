# EGPM + fuzzy planner + RANNC tuned for this robot (ours), beside the paper's gains
# (mm_egpm_fuzzy_nn), which lift the castor at 1.8 s. Changes, all ours:
#   self_motion_speed_scale 0.1: the planner commands sgn(dw/dq) times a share of the
#     speed headroom; with the full limits (10 rad/s wheels) the self-motion tips the
#     platform. A tenth of the limits keeps it gentle.
#   rannc.K 3 with a boundary layer of 0.05: the sign term at K = 10 chatters the
#     wheels at 1 kHz.
#   rannc.K_I 30: holds the arm against gravity sooner (the networks start untrained).
kind: mobile_control
description: "EGPM + fuzzy planner + RANNC, tuned for this robot (ours)"
duration: 20.0
control_period: 0.001
controller: rannc
objectives:
  - name: manipulability
    params: {w1_safe: 0.1}
  - name: tip_over
    params: {}
null_space_continuity: procrustes
planner_weights: [0.5, 0.5]
self_motion_speed_scale: 0.1
rannc:
  num_hidden: 200
  Lambda: [2.0, 2.0, 2.0, 2.0, 2.0]
  K_P: [25.0, 25.0, 25.0, 25.0, 25.0]
  K_I: [30.0, 30.0, 30.0, 30.0, 30.0]
  K: [3.0, 3.0, 3.0, 3.0, 3.0]
  gamma: 0.01
  weight_scale: 0.05
  seed: 0
  boundary_layer: 0.05
# Integration (ours; the paper does not say): one explicit RK2 step per control
# period. The controller holds τ over the period, so the motion within it is
# smooth; against RK3 at accuracy 1e-8 the task error differs by ~1e-8 m
# (tests/test_mobile_control.py), at 2 instead of 3 derivative evaluations.
simulator_config:
  integration_scheme: runge_kutta2
  max_step_size: 0.001
  use_error_control: false
