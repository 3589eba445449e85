# Contact stiffness k_N x 2, 4, 8, 16 at Phi = 0.58, where the packing-density study damps most (docs/model.md
# section 7; x 1 is that study's 0.58 case, docs/results/stiffness). The contact time falls with 1/sqrt(k_N): the
# preparation's dt follows it (steps_per_contact), and the run's dt is halved for x 8 and x 16 so that the
# shortest contact keeps at least 5 steps. Each packing is the packing-density protocol's at the variant's
# stiffness, from the protocol's own bed (damper_stiffness_base.yaml, docs/prepare.md "A deposition at its
# own stiffness"): the compression and the rest at 0.58 take 1.4 to 4 times the steps of the default's. The
# bed is rained once, by the first variant (about 15 minutes on two cores), and read by the others from
# the packing cache (docs/prepare.md, "The bed cache"), where the packings are cached too.
kind: study
base: damper_stiffness_base.yaml
combine: zip
vary:
  powder.stiffness: [11284, 22568, 45136, 90272]
  time.dt: [2.5e-6, 2.5e-6, 1.25e-6, 1.25e-6]
plot: {x: powder.stiffness}
collect: [phi, packing_meta.top_pressure_pa, packing_meta.mean_coordination, packing_meta.sliding_fraction,
          zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m, energy.dissipated_friction,
          energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
