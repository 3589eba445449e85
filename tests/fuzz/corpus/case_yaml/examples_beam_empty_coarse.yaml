# A coarse variant of beam_empty.yaml (hex8 of 2 mm, 2 mm walls) for quick checks: the hollow beam with its
# 18 x 18 x 110 mm cavity from z = 2 mm, clamped at z = 0, loaded by 1e5 Pa on the face x = 0 (ramp 5 ms, hold
# 1 ms, release at 6 ms), then free oscillation until 12 ms (4.7 periods of its first mode, 788 Hz: fewer
# than the six minima zeta_bar_5 needs, so it stays null; `pdamp analyze --partial` reads the rest).
kind: structure
threads: 2
time:
  dt: 2.5e-6
  duration: 0.012
  rho_inf: 0.8
mesh:
  box:
    size: [0.020, 0.020, 0.132]
    element_size: 0.002
    cavities:
      - {min: [0.002, 0.002, 0.002], size: [0.016, 0.016, 0.110]}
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
