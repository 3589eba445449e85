# Coefficient of friction mu = 0.0 to 0.7 in steps of 0.1, e = 0.4 (docs/model.md section 7), at Phi = 0.58, where
# the packing-density study damps most (docs/results/README.md). The packing is the 0.58 one of the protocol of
# the paper's studies (examples/packing_phi.yaml), prepared once into <out>/packings; a copy of the
# packing-density study's packings/ folder there is reused as it is (the study skips a preparation whose case is
# unchanged), so that every study at this density runs on the same particles.
kind: study
base: damper_prepared_base.yaml
prepare: ../packing_phi.yaml
vary:
  powder.friction: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
collect: [phi, packing_meta.top_pressure_pa, zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m,
          energy.dissipated_friction, energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
plot: {x: powder.friction}
