# Seed 001: Theorem 1 (controller: !Nonlinear, the estimate â fixed) against
# Theorem 2 (!Adaptive, â(0) adapted) on the planar arm of planar_adaptive,
# under parameter error (â(0) = initial_estimate_scale · a) and an unmodelled
# payload at the end effector (the plant's; the controllers do not know it).
# A tag replaces the whole controller block (its gains at their defaults, the
# paper's), so `controller` comes before the path into it.
# 2 × 4 × 3 = 24 runs of 8 s (the paper's run): about a minute on 2 cores.
description: "Theorem 1 against Theorem 2 under parameter error and an unmodelled payload"
base: planar_adaptive
vary:
  controller: [!Adaptive {}, !Nonlinear {}]
  controller.initial_estimate_scale: [0.25, 0.5, 1.0, 1.5]
  model_error.payload.mass: [0.0, 0.5, 1.0]
# rms_position_error_late (4–8 s) below 2 mm: the task is kept (planar_adaptive,
# â(0) = 0.5 a, reaches 0.5 mm; Theorem 1 with that fixed estimate 4 mm).
task_tolerance: 0.002
