# The acceptance study of docs/results/: Phi = 50, 52, 54, 56, 58 and 60 %, D50 = 1 mm, every other value the
# paper's default. phi_d50_1mm.yaml has the full 1 % steps.
kind: study
base: ../damper_default.yaml
vary:
  packing.prepare.packing_density: [0.50, 0.52, 0.54, 0.56, 0.58, 0.60]
plot: {x: packing.prepare.packing_density}
