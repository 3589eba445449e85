# The control runs of the acceptance study (docs/results/phi/): Phi = 0.58 and 0.60 made by the gas fill instead
# of settling and compressing, so that the same densities exist in both preparations. phi_d50_1mm_even.yaml fills
# 0.50 to 0.56 and settles 0.58 and 0.60; comparing the two at 0.58 and 0.60 separates the effect of the density
# from that of the packing's state (a jammed, pre-stressed bed against an unjammed arrangement at rest).
kind: study
base: ../damper_default.yaml
vary:
  packing.prepare.packing_density: [0.58, 0.60]
  packing.prepare.preparation:
    - {method: fill}
    - {method: fill}
combine: zip
label: "phi{packing.prepare.packing_density}_fill"
plot: {x: packing.prepare.packing_density}
