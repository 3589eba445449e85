kind: damper
orientation: horizontal
time: {dt: 1.0e-6, duration: 1.0e-4, rho_inf: 0.8}
mesh:
  box:
    size: [0.004, 0.004, 0.006]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.001], size: [0.002, 0.002, 0.003]}
loads:
  - {face_set: load, pressure: 1.0e5, curve: [[0, 0], [1.0e-5, 1], [2.0e-5, 0]]}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27, wall_friction: 0.3}
interface: cavity
packing: {file: packing.csv, place: cavity, max_initial_overlap: 0.1, max_wall_overlap: 0.1}
coupling: {tolerance: 1.0e-3, max_iterations: 50, on_max_iterations: continue, predictor: constant, relaxation: aitken, relaxation_factor: 0.5, reevaluation: faces, substeps: 2}
analysis: {component: uy, from: 2.0e-5, measured: curve.csv}
output: {series_interval: 1.0e-5, snapshot_interval: 5.0e-5}
