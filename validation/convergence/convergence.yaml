# Is the damping figure converged? (docs/results/README.md, "Convergence"). The default damper on the protocol's
# 0.58 packing, one setting tightened at a time against the packing-density study's 0.58 variant (coupling
# tolerance 1e-3, dt 2.5 us, Newton 1e-2 / 1e-5), which is the reference row:
# - coupling tolerance 1e-5;
# - dt 1.25 us (24,000 steps);
# - strict Newton tolerances (residual 1e-4, increment 1e-9: the earlier defaults, docs/fem.md);
# - four powder steps per structural step (coupling.substeps 4, docs/coupling.md), the multi-rate option
#   whose default this measurement decides (issue 12: a relaxed setting must move the damping figures by
#   less than a tenth of the seed spread).
# The packings are prepared by examples/packing_phi.yaml, or reused from the packing-density study: copy its
# packings/ folder into this study's --out folder first (validation/convergence/run.sh does).
kind: study
base: base.yaml
prepare: ../../examples/packing_phi.yaml
combine: zip
vary:
  # in the order of their cost: the multi-rate run first, the halved dt (twice the steps) last
  coupling.tolerance: [1.0e-3, 1.0e-5, 1.0e-3, 1.0e-3]
  time.dt: [2.5e-6, 2.5e-6, 2.5e-6, 1.25e-6]
  newton.residual_tolerance: [1.0e-2, 1.0e-2, 1.0e-4, 1.0e-2]
  newton.increment_tolerance: [1.0e-5, 1.0e-5, 1.0e-9, 1.0e-5]
  coupling.substeps: [4, 1, 1, 1]
label: "tol{coupling.tolerance}_dt{time.dt}_newton{newton.residual_tolerance}_m{coupling.substeps}"
collect: [phi, substeps, zeta_1, zeta_2, zeta_bar_5, frequency_hz, tip_release_m, coupling_iterations_mean,
          energy.dissipated_friction, energy.dissipated_normal, wall_s, status]
plot: {x: coupling.tolerance, y: [zeta_1, zeta_2, zeta_bar_5]}
