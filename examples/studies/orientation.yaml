# Orientation: upright (clamp at the bottom), upside down (clamp at the top) and horizontal (gravity across
# the beam, perpendicular to the load), at Phi = 54 % and 58 % (docs/model.md section 7).
kind: study
base: ../damper_default.yaml
vary:
  orientation: [upright, upside_down, horizontal]
  packing.prepare.packing_density: [0.54, 0.58]
plot: {x: orientation}
