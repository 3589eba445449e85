kind: dem
time: {dt: 1.0e-6, duration: 1.0e-4}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, surface_energy: 0.1, rolling_friction: 0.01}
particles: {file: particles.csv, max_initial_overlap: 0.2}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1], friction: 0.3}
  - name: lid
    point: [0, 0, 0.002]
    normal: [0, 0, -1]
    motion: {times: [0, 1.0e-4], displacements: [[0, 0, 0], [0, 0, -1.0e-4]]}
output: {series_interval: 1.0e-5, snapshot_interval: 0, trace: [0, 1]}
