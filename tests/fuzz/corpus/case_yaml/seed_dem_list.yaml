kind: dem
threads: 1
time: {dt: 1.0e-6, duration: 1.0e-4}
gravity: [0, 0, -9.81]
powder: {stiffness_rule: {penetration: 0.055, max_velocity: 0.35}, restitution: 0.4, friction: 0.4, poisson: 0.3}
neighbour: {skin: 1.0e-4}
particles:
  list:
    - {id: 0, position: [0, 0, 1.0e-3], velocity: [0, 0, -0.1], angular_velocity: [0, 0, 0], radius: 5.0e-4, kinematic: false}
    - {id: 3, position: [0, 0, 3.0e-3], radius: 5.0e-4, kinematic: true}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1], motion: {velocity: [0, 0, 0.01]}}
