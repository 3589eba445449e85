# The small case on which each preparation shortcut is measured against the seed spread
# (validation/prep_shortcuts/run.sh, docs/performance.md "Preparation"): the protocol of the paper's studies
# (examples/packing_phi.yaml) in the paper's 18 x 18 x 110 mm cavity, with D50 = 2 mm (about 4,800 particles;
# k_N and gamma scaled with the size as docs/prepare.md's proxy: 11284 N/m and 4 gamma_0 = 1.36 J/m^2), five
# targets from 0.50 to 0.58 (0.60 jams this coarse bed), one thread, about 3 minutes.
kind: packing
packing_density: [0.50, 0.52, 0.54, 0.56, 0.58]
threads: 1
time: {steps_per_contact: 7.5, max_duration: 8}
powder:
  stiffness: 11284
  distribution: {d50: 2.0e-3}
preparation:
  deposition: rain
  surface_energy: 1.36
  rolling_friction: 0.1
  compression: {surface_energy: 1.36, rolling_friction: 0.03, friction: 0.15, gravity: false}
  relaxation_law: deposition
  max_relaxation_time: 1.0
