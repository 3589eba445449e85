# Adhesion: surface energy 0, 0.5, 1 and 2 x gamma_0, gamma_0 = 85 mJ/m^2 (the real powder's 0.06 mJ/m^2
# scaled by the square of the size scale factor), at Phi = 56 % and 58 % (MODEL.md section 7).
kind: study
base: ../damper_default.yaml
vary:
  powder.surface_energy: [0.0, 0.0425, 0.085, 0.170]
  packing.prepare.packing_density: [0.56, 0.58]
plot: {x: powder.surface_energy}
