# Variant upside_down_packing_phi0.580 of the study ../../../../examples/studies/orientation.yaml: orientation = upside_down, packing.file = (outside the repository)/runs/s6/orientation/packings/packing_phi0.580.csv
# base case: ../../../../examples/studies/damper_prepared_base.yaml
kind: damper
threads: 2
orientation: upside_down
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
  file: "(outside the repository)/runs/s6/orientation/packings/packing_phi0.580.csv"
coupling: {tolerance: 1.0e-3, predictor: taylor}
output: {snapshot_interval: 1.5e-3}
