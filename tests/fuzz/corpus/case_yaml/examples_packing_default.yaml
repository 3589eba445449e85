# The paper's packing (docs/model.md section 5, step 1): D50 = 1 mm powder of 316L, k_N 5642 N/m, e 0.4, mu 0.4,
# at packing density 0.58 in the 18 x 18 x 110 mm cavity. Everything not given is the paper's default
# (docs/prepare.md); the preparation is the protocol of the paper's studies (examples/packing_phi.yaml) with one
# target: a bed rained with 4 gamma_0 and rolling resistance 0.1, compressed without gravity with 4 gamma_0,
# friction 0.15 and rolling resistance 0.03, at rest in the closed box with gravity and the deposition's law. The
# packing file records this preparation; the damper run uses the powder's own law.
#   pdamp prepare examples/packing_default.yaml --out results/packing_default.csv
kind: packing
packing_density: 0.58
threads: 2
time: {steps_per_contact: 7.5, max_duration: 8}
preparation:
  deposition: rain
  surface_energy: 0.34
  rolling_friction: 0.1
  compression: {surface_energy: 0.34, rolling_friction: 0.03, friction: 0.15, gravity: false}
  relaxation_law: deposition
  max_relaxation_time: 1.0   # the weight put back on a dense box takes 0.3 s and more to settle
