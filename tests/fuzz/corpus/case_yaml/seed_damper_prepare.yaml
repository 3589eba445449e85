kind: damper
time: {dt: 1.0e-6, duration: 1.0e-4}
mesh:
  box:
    size: [0.004, 0.004, 0.006]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.001], size: [0.002, 0.002, 0.003]}
loads:
  - {face_set: load, pressure: 1.0e5, curve: [[0, 0], [1.0e-5, 1], [2.0e-5, 0]]}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
packing:
  prepare:
    packing_density: 0.55
    seed: 3
    cavity: {size: [0.002, 0.002, 0.003]}
    method: fill
    powder:
      distribution: {d50: 0.4e-3}
