# curve_skeleton: added with its stage
