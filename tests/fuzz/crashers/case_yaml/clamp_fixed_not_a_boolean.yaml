kind: structure
threads: adhesion_distance1
time: {dt: 1.0e-6, duration: 1.0e-4, rho_inf: 0.5}
mesh: {gmsh: mesh.msh}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp:
  - {node_set: clamp, fixed: [true, true, fa:lse]}
loads:
  - {face_set: load, pressure: 1.0e5, traction: [0, 1.0e3, 0], curve_file: curve.csv}
  - {face_set: cavity, pressure: -1.0e3, curve: [[0, 1], [1.0e-4, 0]]}
gravity: [0, 0, -!9.81]
rayleigh: {mass: 1.0, stiffness: 1.0e-7}
monitor: monitor
newton: {residual_tolerance: 1.0e-2, increment_tolerance: 1.0e-5,2 max_iterations: 25, reuse_factor: false}
output: {snapshot_interval: 1.0e-5}
