# Particle size D50 = 1.0, 0.5 and 0.25 mm at Phi = 58 % (docs/model.md section 7), the distribution, k_N and dt
# scaled together (zip). Each size over its own range of Phi: phi_d50_1mm.yaml, phi_d50_0p5mm.yaml,
# phi_d50_0p25mm.yaml.
kind: study
base: ../damper_default.yaml
combine: zip
vary:
  packing.prepare.powder.distribution.d50: [1.0e-3, 0.5e-3, 0.25e-3]
  packing.prepare.powder.distribution.r_min: [0.353414e-3, 0.176707e-3, 0.0883535e-3]
  packing.prepare.powder.distribution.r_max: [0.707385e-3, 0.3536925e-3, 0.17684625e-3]
  powder.stiffness: [5642, 2821, 1410.5]
  time.dt: [2.5e-6, 1.25e-6, 0.625e-6]
plot: {x: packing.prepare.powder.distribution.d50}
