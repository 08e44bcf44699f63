# Nonlinear multi-priority controller (Theorem 1), exact parameters (paper Fig. 2).
kind: planar
description: "Nonlinear multi-priority controller (Theorem 1), exact parameters (paper Fig. 2)"
duration: 8.0
# Theorem 1, a_hat = initial_estimate_scale * a fixed; K, k1 the defaults.
controller: !Nonlinear
  initial_estimate_scale: 1.0
resolver: recursive
tasks:
  # Priority 1: end-effector position on the circle [sin(0.25 t) + 0.2, cos(0.25 t) + 0.15] m.
  - kind: end_effector_position
    gain: [5.0, 5.0]
    reference_offset: [0.2, 0.15]
    reference_radius: 1.0
    reference_rate: 0.25
  # Priority 2: absolute angle of link 4, pi/2 - 0.25 t (perpendicular to the path).
  - kind: link_angle
    index: 4
    gain: [4.0]
    reference_offset: [1.5707963267948966]
    reference_rate: -0.25
  # Priority 3: joint 1 held at 35 deg.
  - kind: joint_angle
    index: 1
    gain: [4.0]
    reference_offset: [0.6108652381980153]
