# The protocol of examples/packing_phi.yaml at D50 = 0.5 mm (about 250,000 particles in the cavity), for the
# particle-size study (docs/model.md section 7: Phi 0.56 to 0.62): the distribution scaled by 1/2, k_N by the
# stiffness rule with r_max (2821 N/m), dt with the contact time, and the cohesion scaled with the size squared so
# that the ratio of weight to adhesion stays the 1 mm protocol's: 4 gamma_0 = 0.085 J/m^2 (gamma_0 = 21.25 mJ/m^2
# at this size). A preparation of hours on 2 threads (docs/performance.md, "Scale"); it checkpoints every 15 min:
#   pdamp prepare examples/packing_phi_d05.yaml --out results/packings_phi_d05
#   pdamp prepare examples/packing_phi_d05.yaml --out results/packings_phi_d05 --resume   # after a stop
kind: packing
packing_density: [0.56, 0.57, 0.58, 0.59, 0.60, 0.61, 0.62]
threads: 2
time: {steps_per_contact: 7.5, max_duration: 8}
powder:
  distribution: {d50: 0.5e-3, sigma: 0.2707, r_min: 0.176707e-3, r_max: 0.3536925e-3}
preparation:
  deposition: rain
  surface_energy: 0.085
  rolling_friction: 0.1
  compression: {surface_energy: 0.085, rolling_friction: 0.03, friction: 0.15, gravity: false}
  relaxation_law: deposition
  max_relaxation_time: 1.0
