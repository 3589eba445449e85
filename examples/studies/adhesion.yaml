# Adhesion: surface energy 0, 0.5, 1 and 2 x gamma_0, gamma_0 = 85 mJ/m^2 (the real powder's 0.06 mJ/m^2
# scaled by the square of the size scale factor), at Phi = 56 % and 58 % (docs/model.md section 7).
#
# Phi = 0.56 lies below any bed this powder settles into, so it is made by the gas fill (docs/prepare.md), and
# 0.58 as in the default case; the whole packing.prepare mapping is varied to tie each density to its preparation.
# A gas-filled powder is not at rest under gravity: without enough adhesion it falls in the cavity and hardly
# damps (docs/results/README.md, the packing-density study).
kind: study
base: ../damper_default.yaml
vary:
  powder.surface_energy: [0.0, 0.0425, 0.085, 0.170]
  packing.prepare:
    - {packing_density: 0.56, seed: 1, powder: {distribution: {d50: 1.0e-3}}, preparation: {method: fill}}
    - {packing_density: 0.58, seed: 1, powder: {distribution: {d50: 1.0e-3}}, preparation: {surface_energy: 0.34}}
label: "gamma{powder.surface_energy}_v{index}"   # v1, v3, v5, v7: Phi 0.56; v2, v4, v6, v8: 0.58
plot: {x: powder.surface_energy}
