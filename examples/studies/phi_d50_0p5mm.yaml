# Phi = 56 % to 62 %, D50 = 0.5 mm (about 250,000 particles; docs/model.md section 7, particle size): the
# packing-density study's protocol at half the size (examples/packing_phi_d05.yaml: the distribution scaled by
# 1/2, k_N by the stiffness rule with r_max, 2821 N/m, the cohesion with the size squared), its packings made once
# into <out>/packings; the damper runs at the scaled k_N and dt (1.25 us: 24,000 steps over the 30 ms). A long
# study: the preparation takes about 8 to 10 h on 2 threads and checkpoints every 15 min (interrupted, the study
# goes on with it when run again); each variant about 20 min on 2 threads (docs/performance.md, "Scale").
kind: study
base: damper_prepared_base.yaml
prepare: ../packing_phi_d05.yaml
vary:
  powder.stiffness: [2821]
  time.dt: [1.25e-6]
  packing.file:
    - "{prepared}/packing_phi0.560.csv"
    - "{prepared}/packing_phi0.570.csv"
    - "{prepared}/packing_phi0.580.csv"
    - "{prepared}/packing_phi0.590.csv"
    - "{prepared}/packing_phi0.600.csv"
    - "{prepared}/packing_phi0.610.csv"
    - "{prepared}/packing_phi0.620.csv"
label: "d05_{packing.file|stem}"
collect: [phi, packing_meta.top_pressure_pa, packing_meta.mean_coordination, packing_meta.sliding_fraction,
          zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m, n_particles, energy.dissipated_friction,
          energy.dissipated_normal, coupling_iterations_mean, wall_s, status]
plot: {x: [phi, packing_meta.top_pressure_pa], y: [zeta_1, zeta_2, zeta_bar_5]}
