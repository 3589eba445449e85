# The packings of the paper's packing-density study (docs/model.md sections 5 and 7): D50 = 1 mm, the 18 x 18 x
# 110 mm cavity, Phi = 0.50 to 0.60 in steps of 0.01, all from one bed and one compression (docs/prepare.md,
# "The protocol of the paper's studies"):
# - the bed is rained in grid layers at 0.2 m/s from just above its surface, with the cohesion of a fine metal
#   powder, 4 gamma_0 (0.34 J/m^2; gamma_0 = 85 mJ/m^2 is the real powder's 0.06 mJ/m^2 scaled with the size
#   squared), and rolling resistance 0.1: it settles at about 0.44;
# - the plate compresses it with 4 gamma_0, friction 0.15 and rolling resistance 0.03 (less friction than the
#   powder's, so that the bed reaches 0.60) and without gravity: with frictionless side walls and no weight the
#   stress is the same all along the column, so the bed compacts evenly and cannot slump under its own weight
#   (with gravity, in this 110 mm cavity, the loose targets slumped to 0.565 under an empty top; docs/prepare.md);
# - each target's packing is cut from the bed, closed into the cavity's box, and rests there with gravity and
#   the deposition's law, which holds it as the plate left it.
# The time step is twice the default (7.5 steps per shortest contact): the same deposited density and plate
# pressures within the realisations' scatter (docs/prepare.md).
#   pdamp prepare examples/packing_phi.yaml --out results/packings_phi
kind: packing
packing_density: 0.58
seed: 1
threads: 2
time: {steps_per_contact: 7.5, max_duration: 8}
preparation:
  bed_target: 0.60
  deposition: rain
  surface_energy: 0.34
  rolling_friction: 0.1
  compression: {surface_energy: 0.34, rolling_friction: 0.03, friction: 0.15, gravity: false}
  relaxation_law: deposition
  max_relaxation_time: 1.0   # the weight put back on a dense box takes 0.3 s and more to settle
