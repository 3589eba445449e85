# The seed spread of the default damper (docs/results/README.md, "Convergence"): examples/damper_default.yaml,
# whose packing is prepared by the protocol of the paper's studies at 0.58, with three packing seeds (sizes, grid
# offsets, initial velocities). Each variant prepares its own packing (about 25 min on 2 threads) and runs.
kind: study
base: ../../examples/damper_default.yaml
vary:
  coupling.tolerance: [1.0e-3]
seeds: [1, 2, 3]
seed_key: packing.prepare.seed
label: "seed{seed}"
collect: [phi, packing_meta.top_pressure_pa, packing_meta.mean_coordination, zeta_1, zeta_2, zeta_bar_5,
          frequency_hz, tip_release_m, energy.dissipated_friction, energy.dissipated_normal, wall_s, status]
