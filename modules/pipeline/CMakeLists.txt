medskel_add_module(pipeline
  SOURCES src/pipeline.cpp
  DEPENDS medskel::curve_skeleton medskel::surface_skeleton medskel::geodesic medskel::medial medskel::io
          medskel::cloud)
