kind: packing
packing_density: [0.52, 0.55, 0.58]
threads: 1
seed: 2
cavity: {size: [0.018, 0.018, 0.110]}
powder:
  distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
  density: 8000
  restitution: 0.4
  friction: 0.4
preparation:
  method: settle
  deposition: rain
  friction: 0.1
  surface_energy: 0.05
  compression_speed: 0.05
  bed_target: 0.6
