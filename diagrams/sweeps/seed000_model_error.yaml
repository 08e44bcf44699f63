# Seed 000: the model-free RANNC (EGPM + fuzzy planner, well posed:
# mm_egpm_fuzzy_nn_learning) against the model-based DLS-GPM baseline
# (mm_dls_gpm_tuned) on a plant their models do not match: an unmodelled
# payload at the end effector, arm links heavier than the controllers' data,
# and noise on the measured joint positions (rad or m, one seed a run). At
# position_std 0 the seed changes nothing, so those runs repeat each other (a
# check that a run depends only on its scenario).
# 2 × 2 × 2 × 2 × 2 = 32 runs of 5 s (the paper's runs are 20 s; 5 s keeps the
# sweep to about a minute and a half on 2 cores and still shows the early
# lift-offs; the late-error window is 2.5–5 s).
description: "RANNC against DLS-GPM under payload, link-mass and sensor-noise model error"
duration: 5.0
vary:
  base: [mm_egpm_fuzzy_nn_learning, mm_dls_gpm_tuned]
  model_error.payload.mass: [0.0, 1.0]
  model_error.link_mass_scale: [[1.0, 1.0, 1.0], [1.2, 1.2, 1.2]]
  model_error.sensor_noise.position_std: [0.0, 0.001]
  model_error.sensor_noise.seed: [0, 1]
# rms_position_error_late below 1 mm: the task is kept (the exact-model runs
# reach 6 µm (DLS) and 0.57 mm (RANNC) over 10–20 s, see the README).
task_tolerance: 0.001
