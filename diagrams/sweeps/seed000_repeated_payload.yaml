# Seed 000, round 2: does learning hold where a fixed integral does not? RANNC
# learning (mm_egpm_fuzzy_nn_repeated) against the same controller with the network
# frozen and its integral gain matched to the learning run's measured adaptation
# gain (mm_egpm_fuzzy_nn_repeated_pid) and with the best K_I of a grid
# (mm_egpm_fuzzy_nn_repeated_best_pid), on the repeated path, over three network
# seeds and an unmodelled payload at the end effector of 0-3 kg (the plant's; no
# controller knows it). The DLS-GPM baseline with an integral at RANNC's bandwidth
# is the companion sweep seed000_repeated_payload_dls (it has no network seed, a
# field a sweep varies on every base). The hierarchical QP (mm_hqp_repeated:
# N_i >= 20 N as a hard constraint on its nominal model) is the fourth base: does
# a hard support-force constraint keep the wheels down where the tip-over
# objective does not, and at what cost in tracking? (Its seed has no effect:
# its three runs at each payload are identical.)
# 4 × 3 × 4 = 48 runs of 24 s (six 4 s laps), about three minutes on 2 cores.
description: "RANNC learning against the matched-integral and the tuned PID, and the hierarchical QP with N_i >= 20 N hard, repeated path, payload 0-3 kg, three seeds"
vary:
  base: [mm_egpm_fuzzy_nn_repeated, mm_egpm_fuzzy_nn_repeated_pid,
         mm_egpm_fuzzy_nn_repeated_best_pid, mm_hqp_repeated]
  controller.seed: [0, 1, 2]
  model_error.payload.mass: [0.0, 1.0, 2.0, 3.0]
# rms_position_error_late (12-24 s) below 3 mm: the task is kept.
task_tolerance: 0.003
