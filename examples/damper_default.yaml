# The paper's default damper (docs/model.md section 5): the hollow 316L cantilever (20 x 20 x 132 mm, cavity
# 18 x 18 x 110 mm from z = 2 mm, hex8 of 1 mm, clamped at z = 0) completely filled with powder of D50 = 1 mm
# at Phi = 58 % (34,256 particles), upright (gravity -z). A side load of 1e5 Pa on x = 0 is ramped over
# 5 ms, held 1 ms and released at 6 ms; the beam then rings down freely until 30 ms. The packing is prepared
# first (pdamp prepare's procedure, docs/prepare.md) and cached in the packing cache (docs/workflow.md; about 15 minutes on two
# cores, estimated from the measured phases of docs/performance.md, "Preparation"; the packing-density study prepares its eleven packings from one bed, examples/studies/phi_d50_1mm.yaml).
kind: damper
threads: 2
orientation: upright
time: {dt: 2.5e-6, duration: 0.03, rho_inf: 0.8}
mesh:
  box:
    size: [0.020, 0.020, 0.132]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.002], size: [0.018, 0.018, 0.110]}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp:
  - {node_set: clamp}
loads:
  - face_set: load
    pressure: 1.0e5
    curve: [[0, 0], [5.0e-3, 1], [6.0e-3, 1], [6.0e-3, 0]]
monitor: monitor
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27, surface_energy: 0}
packing:
  prepare:
    packing_density: 0.58
    seed: 1
    powder:
      distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    # The protocol of the paper's studies (docs/prepare.md, examples/packing_phi.yaml): a bed rained with the
    # cohesion of a fine metal powder (4 gamma_0 = 0.34 J/m^2; gamma_0 = 85 mJ/m^2 is the real powder's
    # 0.06 mJ/m^2 scaled with the size squared) and rolling resistance 0.1, compressed without gravity with
    # 4 gamma_0, friction 0.15 and rolling resistance 0.03, at rest in the closed box with gravity and the
    # deposition's law. The damper itself runs with the powder above (no adhesion).
    time: {steps_per_contact: 7.5, max_duration: 8}
    preparation:
      deposition: rain
      surface_energy: 0.34
      rolling_friction: 0.1
      compression: {surface_energy: 0.34, rolling_friction: 0.03, friction: 0.15, gravity: false}
      relaxation_law: deposition
      max_relaxation_time: 1.0   # the weight put back on a dense box takes 0.3 s and more to settle
coupling: {tolerance: 1.0e-3, predictor: taylor}
output: {snapshot_interval: 1.5e-3}
