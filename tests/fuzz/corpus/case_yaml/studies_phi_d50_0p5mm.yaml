# Phi = 56 % to 62 %, D50 = 0.5 mm (about 250,000 particles): the same distribution scaled by 1/2, k_N scaled
# with r_max (2821 N/m, c_g and V_max of the stiffness rule kept) and dt with the contact time (1.25 us),
# docs/model.md section 5. A long study: each variant runs the 30 ms at twice the steps with eight times the
# particles of D50 = 1 mm.
kind: study
base: ../damper_default.yaml
vary:
  packing.prepare.packing_density: [0.56, 0.57, 0.58, 0.59, 0.60, 0.61, 0.62]
  packing.prepare.powder.distribution.d50: [0.5e-3]
  packing.prepare.powder.distribution.r_min: [0.176707e-3]
  packing.prepare.powder.distribution.r_max: [0.3536925e-3]
  powder.stiffness: [2821]
  time.dt: [1.25e-6]
plot: {x: packing.prepare.packing_density}
