# Variant stiffness_90272-dt_1.25e-6 of the study ../../../../examples/studies/stiffness.yaml: powder.stiffness = 90272, time.dt = 1.25e-6
# base case: ../../../../examples/studies/damper_stiffness_base.yaml
kind: damper
threads: 2
orientation: upright
time: {dt: 1.25e-6, duration: 0.03, rho_inf: 0.8}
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
powder: {density: 8000, stiffness: 90272, restitution: 0.4, friction: 0.4, poisson: 0.27, surface_energy: 0}
packing:
  prepare:
    packing_density: 0.58
    seed: 1
    powder:
      distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    time: {steps_per_contact: 7.5, max_duration: 8}
    preparation:
      stiffness: 5642.0000000000018
      bed_target: 0.60
      deposition: rain
      surface_energy: 0.34
      rolling_friction: 0.1
      compression: {surface_energy: 0.34, rolling_friction: 0.03, friction: 0.15, gravity: false}
      relaxation_law: deposition
      max_relaxation_time: 1.0
coupling: {tolerance: 1.0e-3, predictor: taylor}
output: {snapshot_interval: 1.5e-3}
