# The acceptance study of docs/results/: Phi = 50, 52, 54, 56, 58 and 60 %, D50 = 1 mm, every other value the
# paper's default. phi_d50_1mm.yaml has the full 1 % steps.
#
# Each density is prepared the way that reaches it (docs/prepare.md): the 110 mm bed of this powder settles at
# 0.595 without adhesion and at 0.5775 with 4 gamma_0, and the plate can compress it only a little further.
# - 0.50 to 0.56, below any settled bed: the gas fill (preparation.method: fill), a uniform random
#   arrangement at the target, put at rest; it is not at rest under gravity and settles in the cavity;
# - 0.58: settled with 4 gamma_0 and compressed (the default case's packing);
# - 0.60: settled without adhesion (0.595) and compressed.
kind: study
base: ../damper_default.yaml
vary:
  packing.prepare.packing_density: [0.50, 0.52, 0.54, 0.56, 0.58, 0.60]
  packing.prepare.preparation:
    - {method: fill}
    - {method: fill}
    - {method: fill}
    - {method: fill}
    - {surface_energy: 0.34}
    - {surface_energy: 0}
combine: zip
label: "phi{packing.prepare.packing_density}"
plot: {x: packing.prepare.packing_density}
