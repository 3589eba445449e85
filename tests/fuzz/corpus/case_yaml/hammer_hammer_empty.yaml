# The proof-of-concept experiment of docs/model.md section 7, without powder: a 20 x 20 x 150 mm 316L beam, the
# first 20 mm held in a vice (its four side faces clamped up to z = 20 mm), vertical, struck near the top by
# an automatic impulse hammer (about 108 N peak, a 0.3 ms half-sine read from hammer_force.csv) on a 4 x 4 mm
# patch of the face x = 0. The cavity (18 x 18 x 110 mm) starts 2 mm above the vice (an assumption: the spec
# gives its size, not its position). The monitor is the centre of the top face, near where the vibrometer
# measured.
kind: structure
threads: 2
time: {dt: 2.5e-6, duration: 0.03, rho_inf: 0.8}
mesh:
  box:
    size: [0.020, 0.020, 0.150]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.022], size: [0.018, 0.018, 0.110]}
sets:
  - {name: vice, from: [x_min, x_max, y_min, y_max], region: {min: [0, 0, 0], max: [0.020, 0.020, 0.020]}}
  - {name: hammer, from: [x_min], region: {min: [0, 0.008, 0.136], max: [0, 0.012, 0.140]}}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp:
  - {node_set: vice}
loads:
  - face_set: hammer
    pressure: 6.75e6            # Pa on 16 mm^2: 108 N at the peak of the curve
    curve_file: hammer_force.csv
gravity: [0, 0, -9.81]
monitor: monitor
output:
  snapshot_interval: 1.0e-3
