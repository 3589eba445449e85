# A small powder case: 1,000 particles of the paper's size distribution fall into a box and settle (~5 s).
kind: dem
time:
  dt: 2.5e-6          # s
  duration: 0.15      # s
gravity: [0, 0, -9.81]
powder:
  density: 8000       # kg/m^3
  stiffness: 5642     # k_N, N/m
  restitution: 0.4
  friction: 0.4
  poisson: 0.27
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    arrangement: random
    count: 1000
    region: {min: [0, 0, 0.001], max: [0.012, 0.012, 0.024]}
    seed: 1
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0]}
  - {name: x_max, point: [0.012, 0, 0], normal: [-1, 0, 0]}
  - {name: y_min, point: [0, 0, 0], normal: [0, 1, 0]}
  - {name: y_max, point: [0, 0.012, 0], normal: [0, -1, 0]}
output:
  series_interval: 1.0e-4
  snapshot_interval: 1.0e-2
  trace: [0, 500]
