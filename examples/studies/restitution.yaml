# Coefficient of restitution e = 0.2 to 0.8 in steps of 0.2, mu = 0.4, Phi = 58 % (docs/model.md section 7).
kind: study
base: ../damper_default.yaml
vary:
  powder.restitution: [0.2, 0.4, 0.6, 0.8]
plot: {x: powder.restitution}
