kind: study
base: base.yaml
vary:
  powder.friction: [0.1, 0.2]
  loads[0].pressure: [1.0e5, 2.0e5]
combine: zip
seeds: [1, 2]
seed_key: packing.seed
labels: [a, b]
collect: [zeta_1, monitor.peak_ux, status]
plot: {x: powder.friction, y: [zeta_1], component: ux}
