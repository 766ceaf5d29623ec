# surface_skeleton: added with its stage
