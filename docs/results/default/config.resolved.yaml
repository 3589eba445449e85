kind: damper
mesh:
  box:
    size:
      - 0.02
      - 0.02
      - 0.13200000000000001
    element_size: 0.001
    cavities:
      - min:
          - 0.001
          - 0.001
          - 0.002
        size:
          - 0.017999999999999999
          - 0.017999999999999999
          - 0.11
material:
  density: 8000
  youngs_modulus: 175000000000
  poisson: 0.27000000000000002
clamp:
  - node_set: clamp
loads:
  - face_set: load
    pressure: 100000
    traction:
      - 0
      - 0
      - 0
gravity:
  - 0
  - 0
  - -9.8100000000000005
rayleigh:
  mass: 0
  stiffness: 0
monitor: monitor
orientation: upright
interface: cavity
packing:
  max_wall_overlap: 0.10000000000000001
  file: (outside the repository)/wt-prepare/results/packing_default.csv
  max_initial_overlap: 0.10000000000000001
  place: cavity
powder:
  density: 8000
  surface_energy: 0
  stiffness: 5642
  restitution: 0.40000000000000002
  friction: 0.40000000000000002
  poisson: 0.27000000000000002
  adhesion_distance: 0
  rolling_friction: 0
  wall_friction: 0.40000000000000002
time:
  dt: 2.5000000000000002e-06
  duration: 0.029999999999999999
  rho_inf: 0.80000000000000004
newton:
  residual_tolerance: 0.01
  increment_tolerance: 1.0000000000000001e-05
  max_iterations: 25
  reuse_factor: true
coupling:
  tolerance: 0.001
  max_iterations: 50
  on_max_iterations: error
  predictor: taylor
  relaxation: none
  relaxation_factor: 1
  reevaluation: faces
neighbour:
  skin: 7.0686357108395515e-05
analysis:
  component: ux
  from: 0.0060000000000000001
output:
  series_interval: 2.9999999999999997e-05
  snapshot_interval: 0.0015
threads: 2
derived:
  n_particles: 34256
  n_nodes: 27152
  n_elements: 17160
  normal_stiffness: 5642
  tangential_stiffness: 4761.4566473988443
  damping_factor: 0.5599959866700831
  r_min: 0.00035343178554197757
  r_max: 0.00070732665468000832
  release_time: 0.0060000000000000001
  cavity_min:
    - 0.001
    - 0.001
    - 0.002
  cavity_max:
    - 0.019
    - 0.019
    - 0.112
  packing_density: 0.57999999999999996
  n_steps: 12000
