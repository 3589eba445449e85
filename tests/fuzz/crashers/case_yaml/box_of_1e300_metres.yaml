kind: structure
time: {dt: 1.0e-6, duration: 1.0e-4}
mesh:
  box:
    size: [1.0e300, 0.004, 0.006]
    element_size: 0.001
