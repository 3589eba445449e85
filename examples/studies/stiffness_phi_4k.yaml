# Phi = 50 % to 60 % at 4 x k_N (22568 N/m), D50 = 1 mm (docs/model.md section 7).
kind: study
base: ../damper_default.yaml
vary:
  packing.prepare.packing_density: [0.50, 0.51, 0.52, 0.53, 0.54, 0.55, 0.56, 0.57, 0.58, 0.59, 0.60]
  powder.stiffness: [22568]
plot: {x: packing.prepare.packing_density}
