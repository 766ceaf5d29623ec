# Preset: slower, finer. Only the keys that differ from default.yaml.
medial:
  max_iterations: 60
geodesic:
  exact_max_mvisits: 0        # exact importance at any cost (about V^2: minutes on thick 100K-vertex shapes)
surface:
  smoothing_iterations: 5
curve:
  max_iterations: 80
  tolerance: 1.0e-6
  node_spacing: 0.005
