# A loose packing of the paper's powder: Phi = 0.50 in the 18 x 18 x 110 mm cavity (29,538 particles of
# D50 = 1 mm), below any bed this powder settles into (0.5775 to 0.595), so made by the gas fill: a uniform random
# arrangement at exactly the target, put at rest (docs/prepare.md). About a minute on one core. In a damper run the
# powder then settles under gravity, and a gap opens under the lid.
#   pdamp prepare examples/packing_loose.yaml --out results/packing_loose.csv
kind: packing
packing_density: 0.50
preparation:
  method: fill
  fill_time: 0.05      # s, the compression of the gas into the cavity
  gas_velocity: 0.2    # m/s, random motion that mixes the gas
