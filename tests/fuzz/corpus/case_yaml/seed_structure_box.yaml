kind: structure
time: {dt: 1.0e-6, duration: 1.0e-4}
mesh:
  box:
    size: [0.004, 0.004, 0.006]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.001], size: [0.002, 0.002, 0.003]}
sets:
  - {name: vice, from: [x_min, x_max], region: {min: [0, 0, 0], max: [0.004, 0.004, 0.002]}}
clamp:
  - {node_set: vice}
loads:
  - {face_set: top, pressure: 1.0e5, curve: [[0, 0], [1.0e-5, 1], [2.0e-5, 0]]}
