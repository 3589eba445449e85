kind: dem
time: {dt: 1.0e-6, duration: 1.0e-4}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.35e-3, r_max: 0.7e-3}
    arrangement: random
    count: 20
    region: {min: [0, 0, 0], max: [0.005, 0.005, 0.005]}
    seed: 7
    velocity: [0, 0, -0.1]
    random_velocity: 0.01
