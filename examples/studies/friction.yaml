# Coefficient of friction mu = 0.0 to 0.7 in steps of 0.1, e = 0.4, Phi = 58 % (docs/model.md section 7).
kind: study
base: ../damper_default.yaml
vary:
  powder.friction: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
plot: {x: powder.friction}
