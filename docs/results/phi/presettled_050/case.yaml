# Phi = 0.50 by the gas fill, left to settle under gravity for 80 ms before the default load (ramp from 80 to
# 85 ms, hold 1 ms, release at 86 ms), then 24 ms of free decay: the loose powder has become a settled bed with a
# clearance under the lid (a partly filled damper) when the beam is excited. Exploratory run of docs/results/phi/.
kind: damper
threads: 2
orientation: upright
time: {dt: 2.5e-6, duration: 0.11, rho_inf: 0.8}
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
    curve: [[0, 0], [0.08, 0], [0.085, 1], [0.086, 1], [0.086, 0]]
monitor: monitor
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27, surface_energy: 0}
packing:
  prepare:
    packing_density: 0.50
    seed: 1
    powder:
      distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    preparation: {method: fill}
coupling: {tolerance: 1.0e-3, predictor: taylor}
output: {snapshot_interval: 5.0e-3}
