# Preset: faster, coarser. Only the keys that differ from default.yaml.
geodesic:
  euclidean_guidance: true    # A* order: fewer vertices per march, rho slightly longer
surface:
  smoothing_iterations: 2
curve:
  max_iterations: 25
  node_spacing: 0.02
run:
  render: false
