# Contact stiffness k_N x 1, 2, 4, 8, 16 at Phi = 0.58, where the packing-density study damps most (docs/model.md
# section 7). The contact time falls with 1/sqrt(k_N): dt is halved for x 8 and x 16 so that the shortest contact
# keeps at least 5 steps. Each packing is prepared by the protocol of the paper's studies (damper_default.yaml's
# packing.prepare) with the variant's k_N, so that its overlaps match the stiffness: five preparations of about
# 35 minutes each (the stiffer ones take more steps), cached in results/packings/.
kind: study
base: ../damper_default.yaml
combine: zip
vary:
  powder.stiffness: [5642, 11284, 22568, 45136, 90272]
  time.dt: [2.5e-6, 2.5e-6, 2.5e-6, 1.25e-6, 1.25e-6]
plot: {x: powder.stiffness}
