# Adhesion in the damper run: surface energy 0, 0.5, 1 and 2 x gamma_0, gamma_0 = 85 mJ/m^2 (the real powder's
# 0.06 mJ/m^2 scaled by the square of the size scale factor, docs/model.md section 7), at Phi = 0.58, where the
# packing-density study damps most, on its packing (see friction.yaml for how the packings are shared). The
# packing is the same for all four: its preparation's cohesion (4 gamma_0 while it is rained and at rest) is part
# of the protocol, and the run's adhesion acts from the load's start on.
kind: study
base: damper_prepared_base.yaml
prepare: ../packing_phi.yaml
vary:
  powder.surface_energy: [0.0, 0.0425, 0.085, 0.170]
  packing.file: ["{prepared}/packing_phi0.560.csv", "{prepared}/packing_phi0.580.csv"]
label: "gamma{powder.surface_energy}_{packing.file|stem}"
collect: [phi, packing_meta.top_pressure_pa, zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m,
          energy.dissipated_friction, energy.dissipated_normal, energy.dissipated_adhesion,
          coupling_iterations_mean, wall_s, status]
plot: {x: powder.surface_energy}
