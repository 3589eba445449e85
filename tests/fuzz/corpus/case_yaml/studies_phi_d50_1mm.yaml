# Packing density Phi = 50 % to 60 % in steps of 1 %, D50 = 1 mm (docs/model.md section 7); every other value the
# paper's default. The eleven packings come from one preparation (examples/packing_phi.yaml: one cohesive bed,
# one compression), made once into <out>/packings before the variants run; each variant reads its file. The
# trend is plotted against Phi (trend.png) and against the plate pressure of the packing (trend_2.png).
kind: study
base: damper_prepared_base.yaml
prepare: ../packing_phi.yaml
vary:
  packing.file:
    - "{prepared}/packing_phi0.500.csv"
    - "{prepared}/packing_phi0.510.csv"
    - "{prepared}/packing_phi0.520.csv"
    - "{prepared}/packing_phi0.530.csv"
    - "{prepared}/packing_phi0.540.csv"
    - "{prepared}/packing_phi0.550.csv"
    - "{prepared}/packing_phi0.560.csv"
    - "{prepared}/packing_phi0.570.csv"
    - "{prepared}/packing_phi0.580.csv"
    - "{prepared}/packing_phi0.590.csv"
    - "{prepared}/packing_phi0.600.csv"
label: "{packing.file|stem}"
collect: [phi, packing_meta.top_pressure_pa, packing_meta.mean_coordination, packing_meta.sliding_fraction,
          zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m, n_particles, energy.dissipated_friction,
          energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
plot: {x: [phi, packing_meta.top_pressure_pa], y: [zeta_1, zeta_2, zeta_bar_5]}
