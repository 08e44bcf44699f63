# The paper's baseline: DLS model-based controller with classic gradient
# projection on w2, paper gains (seed 000, Sec. IV, Eqs. 32, 33).
kind: mobile_control
description: "DLS model-based controller + GPM on w2, paper gains (seed 000 Sec. IV)"
duration: 20.0
control_period: 0.001
controller: dls_gpm
dls:
  alpha: 0.1
  K_D: [10.0, 10.0, 10.0]
  K_P: [25.0, 25.0, 25.0]
  delta: 0.05
  lambda_max: 0.07
  K_N: 0.0   # the printed law (our null-space term off)
