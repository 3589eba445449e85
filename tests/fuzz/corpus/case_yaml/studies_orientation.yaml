# Orientation: upright (clamp at the bottom), upside down (clamp at the top) and horizontal (gravity across the
# beam, perpendicular to the load), at Phi = 0.54 and at 0.58, where the packing-density study damps most
# (docs/model.md section 7), on that study's packings (see friction.yaml for how the packings are shared). Each
# packing was made at rest under gravity along the cavity's axis, floor at the clamp; upside down and
# horizontal, the run turns the gravity, and the powder settles into its new direction during the load ramp.
kind: study
base: damper_prepared_base.yaml
prepare: ../packing_phi.yaml
vary:
  orientation: [upright, upside_down, horizontal]
  packing.file: ["{prepared}/packing_phi0.540.csv", "{prepared}/packing_phi0.580.csv"]
label: "{orientation}_{packing.file|stem}"
collect: [phi, packing_meta.top_pressure_pa, zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m,
          energy.dissipated_friction, energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
plot: {x: orientation}
