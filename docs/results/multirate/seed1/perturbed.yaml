# The paper's default damper (docs/model.md section 5): the hollow 316L cantilever (20 x 20 x 132 mm, cavity
# 18 x 18 x 110 mm from z = 2 mm, hex8 of 1 mm, clamped at z = 0) completely filled with powder of D50 = 1 mm
# at Phi = 58 % (about 32,000 particles), upright (gravity -z). A side load of 1e5 Pa on x = 0 is ramped over
# 5 ms, held 1 ms and released at 6 ms; the beam then rings down freely until 30 ms. The base case of the studies
# that prepare their packings once (`prepare:` of a study, docs/study.md): valid only inside such a study, where
# {prepared} names the folder of the prepared packing files.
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
    pressure: 1.000001e5
    curve: [[0, 0], [5.0e-3, 1], [6.0e-3, 1], [6.0e-3, 0]]
monitor: monitor
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27, surface_energy: 0}
packing:
  file: p058.csv
coupling: {tolerance: 1.0e-3, predictor: taylor}
output: {snapshot_interval: 0.03}
