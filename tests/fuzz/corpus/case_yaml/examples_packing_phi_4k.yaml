# The packing-density protocol (examples/packing_phi.yaml) for a powder of 4 k_N, 22568 N/m (docs/model.md
# section 7: "Phi 50-60 % at 4 x k_N"): the same bed, rained at the default rule's k_N (5642 N/m to the last
# digit), then compressed, closed and rested at 4 k_N with its own dt (docs/prepare.md, "A deposition at its own
# stiffness"). So every packing differs from packing_phi.yaml's only by what the stiffer contacts do after the
# rain. About 2.5 h on two cores at today's rate: the rain (about 15 min) and eleven rests at half the dt.
kind: packing
packing_density: [0.50, 0.51, 0.52, 0.53, 0.54, 0.55, 0.56, 0.57, 0.58, 0.59, 0.60]
threads: 2
time: {steps_per_contact: 7.5, max_duration: 8}
powder: {stiffness: 22568}
preparation:
  stiffness: 5642.0000000000018   # the deposition: the default rule's k_N, so that the bed is packing_phi.yaml's
  deposition: rain
  surface_energy: 0.34
  rolling_friction: 0.1
  compression: {surface_energy: 0.34, rolling_friction: 0.03, friction: 0.15, gravity: false}
  relaxation_law: deposition
  max_relaxation_time: 1.0   # the weight put back on a dense box takes 0.3 s and more to settle
