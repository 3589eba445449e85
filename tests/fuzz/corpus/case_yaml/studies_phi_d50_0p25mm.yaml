# Phi = 56 % to 62 %, D50 = 0.25 mm (about 2 million particles): the distribution scaled by 1/4, k_N = 1410.5
# N/m, dt = 0.625 us (docs/model.md section 5). Very long: meant for a larger machine.
kind: study
base: ../damper_default.yaml
vary:
  packing.prepare.packing_density: [0.56, 0.57, 0.58, 0.59, 0.60, 0.61, 0.62]
  packing.prepare.powder.distribution.d50: [0.25e-3]
  packing.prepare.powder.distribution.r_min: [0.0883535e-3]
  packing.prepare.powder.distribution.r_max: [0.17684625e-3]
  powder.stiffness: [1410.5]
  time.dt: [0.625e-6]
plot: {x: packing.prepare.packing_density}
