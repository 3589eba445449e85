# Packing density Phi = 50 % to 60 % in steps of 1 %, D50 = 1 mm (docs/model.md section 7); every other value the
# paper's default (damper_default.yaml). One packing is prepared per Phi (cached in results/packings/).
kind: study
base: ../damper_default.yaml
vary:
  packing.prepare.packing_density: [0.50, 0.51, 0.52, 0.53, 0.54, 0.55, 0.56, 0.57, 0.58, 0.59, 0.60]
plot: {x: packing.prepare.packing_density}
