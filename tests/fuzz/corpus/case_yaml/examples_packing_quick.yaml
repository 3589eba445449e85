# A quick packing: the paper's powder scaled to D50 = 2.5 mm (k_N and dt scale with it) in the paper's
# 18 x 18 x 110 mm cavity, about 2,200 particles at packing density 0.58. About 20 s on one core.
#   pdamp prepare examples/packing_quick.yaml --out results/packing_quick.csv
kind: packing
packing_density: 0.58
powder:
  distribution: {d50: 2.5e-3}   # sigma 0.2707 and the cut-offs scale with D50
