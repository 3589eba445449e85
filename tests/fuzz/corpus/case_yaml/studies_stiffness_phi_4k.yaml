# Phi = 50 % to 60 % at 4 x k_N (22568 N/m), D50 = 1 mm (docs/model.md section 7): the packing-density study with
# a powder four times as stiff, its packings from the same bed (examples/packing_phi_4k.yaml), the damper run at
# 4 k_N with the default dt (2.5 us: the shortest contact keeps about 7.5 steps, above the 5 required).
kind: study
base: damper_prepared_base.yaml
prepare: ../packing_phi_4k.yaml
vary:
  powder.stiffness: [22568]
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
label: "k22568_{packing.file|stem}"
collect: [phi, packing_meta.top_pressure_pa, packing_meta.mean_coordination, packing_meta.sliding_fraction,
          zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m, n_particles, energy.dissipated_friction,
          energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
plot: {x: [phi, packing_meta.top_pressure_pa], y: [zeta_1, zeta_2, zeta_bar_5]}
