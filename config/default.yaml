# medskel pipeline configuration: every parameter of every stage, with its default.
# This file is compiled into the tools, so they run without it. "x diagonal" means a fraction
# of the input mesh's bounding-box diagonal.
medial:                       # stage 1: shrinking balls (Ma, Bae and Choi 2012)
  initial_radius: 0           # initial ball radius; <= 0 means the bounding-box diagonal
  max_iterations: 30          # cap of the shrinking loop per point
  denoise_planar_deg: 32      # first shrink: reject a ball whose spokes are closer than this (degrees); 0 = off
  denoise_preserve_deg: 20    # later shrinks: keep the previous ball when the spokes are closer than this; 0 = off
  min_radius: 0               # balls with a smaller radius are marked invalid
  contact_tolerance: 0.01     # f2 = the farthest sample within (1 + this) x radius of the centre
  warm_start: true            # Morton order, each ball starts from its predecessor's radius (same radii, fewer queries)
  triangles: true             # shrink against the mesh's triangles too, not only its vertices
geodesic:                     # stage 2: importance rho by fast marching
  euclidean_guidance: false   # A* order: fewer vertices visited but rho up to ~6% longer (approximate)
  pruning: true               # exact speed-up: the shortest edge path bounds rho, the march skips what lies beyond
  shared_sources: true        # exact speed-up: the pairs that start at one vertex share one march
  anchor_spacing: 0           # approximate: march one pair per cell of this x diagonal, extrapolate the rest; 0 = exact
  exact_max_mvisits: 100      # if the exact stage would visit more million vertices, anchors at 0.02 (with a warning); 0 = always exact
surface:                      # stage 3: surface-skeleton mesh
  smoothing_iterations: 3     # constrained Laplacian passes (the paper uses 2 to 5); 0 = off
  importance_threshold: 0.1   # tau as a fraction of the largest rho; vertices below tau move
curve:                        # stage 4: advection of the surface-skeleton mesh, and the graph
  max_iterations: 40          # advection iterations at most
  epsilon: 1.0e-5             # a fan with area below this x diagonal^2 counts as collapsed
  thinness: 0.1               # ... as does a fan with area below this x the sum of its squared spokes
  singular_only: true         # block a collapsed vertex only where the direction field turns back
  singular_neighbours: 8      # ... judged among this many nearest original points
  singular_cosine: 0          # ... two of which point against each other (dot product below this)
  smoothing_weight: 0.1       # weight of the Laplacian pass after each advection iteration
  tolerance: 1.0e-5           # stop when no vertex moved more than this x diagonal
  noise_importance: 0.1       # a ball below this x the largest rho ...
  noise_ratio: 0              # ... and below this x the largest rho one mesh edge away is surface noise: it does not steer; 0 = off (clouds: cloud.noise_ratio)
  min_branch_length: 0.03     # prune leaf branches shorter than this x diagonal ...
  branch_radius_factor: 1.0   # ... or shorter than this x the radius at their junction
  node_spacing: 0.01          # spacing of the graph's nodes along branches, x diagonal
  max_junction_degree: 6      # a junction keeps at most this many branches (its least reaching leaf branches go); < 3 = off
  tip_containment: 0.02       # trim a leaf's end nodes whose ball lies inside another of its branch (to this x its radius): not maximal, not medial; 0 = off
  branch_overlap: 0.5         # merge a leaf branch all of whose nodes lie within this x their radius of the rest of the graph (fans of parallel branches); 0 = off
cloud:                        # point clouds (.pcd, vertex-only .ply, .xyz): how they become a closed surface
  voxel_size: 0.002           # voxel-grid downsampling, cell x diagonal; 0 = off
  outlier_neighbours: 16      # statistical outlier removal: neighbours per point; 0 = off
  outlier_stddev: 1.0         # ... propose a point whose mean neighbour distance is this many deviations above the mean ...
  outlier_local_ratio: 2.0    # ... and drop it if that is also over this x the median of its neighbours' own; 0 = drop every proposed point
  normal_neighbours: 16       # normals (when the cloud has none) and the noise: principal axes of at least this many nearest points ...
  normal_max_neighbours: 256  # ... doubled, up to this many, while the neighbourhoods are less than noise_span x wider than thick
  noise_span: 5.0             # ... (or until they thicken again); their thickness is the noise; 0 = off
  normal_span: 2.0            # ... the normals: the smallest of those neighbourhoods this x wider than the noise
  normal_breadth: 0.3         # ... doubled further while their breadth (second axis over radius) is below this: scan lines; 0 = off
  orientation_neighbours: 10  # ... oriented along a minimum spanning tree of this k-nearest graph, then outward
  repair_given_normals: true  # given normals: a region whose signs its neighbours on the sheet contradict clearly is turned back
  use_given_normals: true     # false: a cloud's own normals are left out and estimated (too noisy to use)
  poisson_depth: 7            # Poisson reconstruction: octree depth (2^depth cells across the cloud)
  poisson_samples_per_node: 1.5  # ... minimum points per octree node (higher: smoother, for noisy clouds)
  poisson_cell_noise: 1.5     # ... octree cells at least this many times the noise (depth lowered until they are; 0 = off)
  poisson_cube_doublings: 2   # ... a surface cut open at Poisson's cube: made again in a cube 2x as large, 1 depth deeper, up to this often
  genus_check: true           # also reconstruct one depth lower; warn when genus or parts differ (topology the resolution decides)
  min_component_fraction: 0.01   # drop reconstructed parts with fewer than this share of the vertices
  unsupported_part_ratio: 3    # drop parts whose median distance to the points is over this x the largest part's; 0 = off
  coverage_distance: 0.02     # surface farther than this x diagonal from every point counts as uncovered ...
  max_uncovered: 0.25         # ... above this share the cloud does not enclose a volume (warning)
  noise_ratio: 0.3            # curve.noise_ratio on a cloud's surface (a scan's noise: its small balls do not steer); 0 = curve's
  bridge_gap: 4.0             # join two graph ends that Poisson capped where the points leave a limb out (a shadow across it), facing each other, at most this x their radii summed apart, and caps whose axes meet in such a void; 0 = off
  fused_loop_share: 0.9       # cut a graph loop where it passes outside the object: in front of the tangent planes of more than this share of its nearest points (two parts Poisson fused); 0 = off
  open_shell_cells: 3.0       # a surface that stays open (a flat patch, a sheet): replaced by a closed shell this many Poisson cells to each side of the points; 0 = off
mesh:                         # mesh files: how loading cleans them
  max_hole_perimeter: 0.1     # fill holes whose perimeter is at most this x diagonal; larger stay open (warning); 0 = none
run:
  threads: 0                  # worker threads; 0 = all cores
  render: true                # write the PNG pictures
  exports: []                 # also write these formats: vtp, swc, graphml, polyline (--export adds)
