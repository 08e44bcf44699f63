# Adaptive controller continued to 11 s, damped pseudo-inverse (lambda = 0.1) on task 3 from 8 s (paper Figs. 6, 7).
kind: planar
description: "Adaptive controller continued to 11 s, damped pseudo-inverse (lambda = 0.1) on task 3 from 8 s (paper Figs. 6, 7)"
duration: 11.0
# Theorem 2, a_hat(0) = initial_estimate_scale * a adapted; K, k1, Gamma the defaults.
controller: !Adaptive
  initial_estimate_scale: 0.5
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
    # Damped pseudo-inverse on the lowest task from 8 s, before the algorithmic
    # singularity (q3 -> 0).
    damping: 0.1
    damping_start_time: 8.0
