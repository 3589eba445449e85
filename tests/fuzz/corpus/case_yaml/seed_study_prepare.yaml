kind: study
base: base.yaml
prepare: base.yaml
vary:
  packing.file: ["{prepared}/packing_0.55.csv", packing.csv]
