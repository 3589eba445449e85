# The coarse empty beam at three Young's moduli: decay curves overlaid (decay.png) and the peak tip
# displacement against the modulus (trend.png). About a minute per variant on 2 threads:
#   build/pdamp study examples/study_beam_stiffness.yaml --jobs 1 --threads 2
kind: study
base: beam_empty_coarse.yaml
vary:
  material.youngs_modulus: [150.0e9, 175.0e9, 200.0e9]
label: "E{material.youngs_modulus}"
collect: [status, n_elements, mass_kg, monitor.peak_ux, wall_s]
plot:
  y: [monitor.peak_ux]
  component: ux
