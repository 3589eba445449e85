# Coefficient of restitution e = 0.2 to 0.8 in steps of 0.2, mu = 0.4 (docs/model.md section 7), at Phi = 0.58,
# where the packing-density study damps most, on its packing (see friction.yaml for how the packings are shared).
kind: study
base: damper_prepared_base.yaml
prepare: ../packing_phi.yaml
vary:
  powder.restitution: [0.2, 0.4, 0.6, 0.8]
collect: [phi, packing_meta.top_pressure_pa, zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m,
          energy.dissipated_friction, energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
plot: {x: powder.restitution}
