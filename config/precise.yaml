# Preset: slower, finer. Only the keys that differ from default.yaml.
medial:
  max_iterations: 60
geodesic:
  exact_max_vertices: 0       # exact importance at any size (V^2: minutes above 100K vertices)
surface:
  smoothing_iterations: 5
curve:
  max_iterations: 80
  tolerance: 1.0e-6
  node_spacing: 0.005
