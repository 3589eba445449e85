# The paper's hollow cantilever without powder (docs/model.md section 5): 20 x 20 x 132 mm steel beam with an
# 18 x 18 x 110 mm cavity from z = 2 mm, hex8 of 1 mm, clamped at z = 0, loaded by 1e5 Pa on the face x = 0
# (ramp 5 ms, hold 1 ms, release at 6 ms), then free oscillation until 30 ms.
kind: structure
threads: 2
time:
  dt: 2.5e-6
  duration: 0.03
  rho_inf: 0.8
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
    pressure: 1.0e5           # Pa; a positive pressure pushes into the solid: here along +x
    curve: [[0, 0], [5.0e-3, 1], [6.0e-3, 1], [6.0e-3, 0]]
gravity: [0, 0, -9.81]
monitor: monitor
output:
  snapshot_interval: 1.0e-3
