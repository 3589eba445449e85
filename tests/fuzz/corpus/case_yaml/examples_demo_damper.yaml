# The quick demo of `make run`: the whole pipeline (prepare a packing, run the coupled damper, analyse the
# decay, plot it) in a few minutes on two cores. The paper's beam and excitation (docs/model.md section 5) at a
# coarser scale: a 24 x 24 x 132 mm beam with 2 mm walls meshed by 2 mm hex8, its 20 x 20 x 112 mm cavity
# filled with particles three times the paper's size (D50 = 3 mm, about 1,500 particles) at Phi = 58 %, with
# k_N scaled with r_max and dt with the contact time as docs/model.md section 5 prescribes for scaled sizes.
kind: damper
threads: 2
orientation: upright
time: {dt: 7.5e-6, duration: 0.03, rho_inf: 0.8}
mesh:
  box:
    size: [0.024, 0.024, 0.132]
    element_size: 0.002
    cavities:
      - {min: [0.002, 0.002, 0.004], size: [0.020, 0.020, 0.112]}
loads:
  - face_set: load
    pressure: 1.0e5
    curve: [[0, 0], [5.0e-3, 1], [6.0e-3, 1], [6.0e-3, 0]]
powder: {density: 8000, stiffness: 16926, restitution: 0.4, friction: 0.4, poisson: 0.27, surface_energy: 0}
packing:
  prepare:
    packing_density: 0.58
    seed: 1
    cavity: {size: [0.020, 0.020, 0.112]}
    preparation: {friction: 0.2}   # only 7 particles across: with the powder's 0.4 the bed jams below 58 %
    powder:
      distribution: {d50: 3.0e-3, sigma: 0.2707, r_min: 1.060242e-3, r_max: 2.122155e-3}
output: {snapshot_interval: 1.5e-3}
