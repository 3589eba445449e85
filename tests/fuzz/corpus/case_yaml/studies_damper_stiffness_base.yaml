# The base case of the contact-stiffness study (examples/studies/stiffness.yaml): the paper's default damper
# (docs/model.md section 5, examples/damper_default.yaml) whose packing is prepared by the packing-density
# protocol (examples/packing_phi.yaml) at the variant's stiffness, from the protocol's own bed: deposited at
# the default rule's k_N (5642 N/m to the last digit, the value examples/packing_phi.yaml resolves to) and
# counted for the protocol's densest target, 0.60 (docs/prepare.md, "A deposition at its own stiffness"). The
# compression, the closing and the rest at 0.58 then use the variant's k_N and dt. The default stiffness is
# not a variant: the packing-density study's 0.58 case is it (its packing is this protocol's at 5642 N/m).
kind: damper
threads: 2
orientation: upright
time: {dt: 2.5e-6, duration: 0.03, rho_inf: 0.8}
mesh:
  box:
    size: [0.020, 0.020, 0.132]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.002], size: [0.018, 0.018, 0.110]}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp:
  - {node_set: clamp}
loads:
  - face_set: load
    pressure: 1.0e5
    curve: [[0, 0], [5.0e-3, 1], [6.0e-3, 1], [6.0e-3, 0]]
monitor: monitor
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27, surface_energy: 0}
packing:
  prepare:
    packing_density: 0.58
    seed: 1
    powder:
      distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    # The protocol of the paper's studies (docs/prepare.md, examples/packing_phi.yaml): a bed rained with the
    # cohesion of a fine metal powder (4 gamma_0 = 0.34 J/m^2; gamma_0 = 85 mJ/m^2 is the real powder's
    # 0.06 mJ/m^2 scaled with the size squared) and rolling resistance 0.1, compressed without gravity with
    # 4 gamma_0, friction 0.15 and rolling resistance 0.03, at rest in the closed box with gravity and the
    # deposition's law. The damper itself runs with the powder above (no adhesion).
    time: {steps_per_contact: 7.5, max_duration: 8}
    preparation:
      stiffness: 5642.0000000000018   # the deposition's k_N: the default rule's (packing_phi.yaml's) to the bit
      bed_target: 0.60                # the bed of the protocol's eleven targets, 0.50 to 0.60
      deposition: rain
      surface_energy: 0.34
      rolling_friction: 0.1
      compression: {surface_energy: 0.34, rolling_friction: 0.03, friction: 0.15, gravity: false}
      relaxation_law: deposition
      max_relaxation_time: 1.0   # the weight put back on a dense box takes 0.3 s and more to settle
coupling: {tolerance: 1.0e-3, predictor: taylor}
output: {snapshot_interval: 1.5e-3}
