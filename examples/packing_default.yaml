# The paper's packing (docs/model.md section 5, step 1): D50 = 1 mm powder of 316L, k_N 5642 N/m, e 0.4, mu 0.4,
# at packing density 0.58 in the 18 x 18 x 110 mm cavity: 34,256 particles. Everything not given is the paper's
# default (docs/prepare.md). About 40 min on one core.
#
# Without adhesion this powder settles to 0.595 in the cavity, and with 2 gamma_0 to 0.583: both above the
# target. So the bed settles with 4 gamma_0, the cohesion of a fine metal powder (gamma_0 = 85 mJ/m^2 is the real
# powder's 0.06 mJ/m^2 scaled to D50 = 1 mm, docs/model.md section 7), to 0.5775, and the plate compresses it to 0.58.
# The packing file records this preparation; the damper run uses the powder's own law (no adhesion).
#   pdamp prepare examples/packing_default.yaml --out results/packing_default.csv
kind: packing
packing_density: 0.58
preparation:
  surface_energy: 0.34   # J/m^2 (4 gamma_0), adhesion while the bed settles and is compressed
