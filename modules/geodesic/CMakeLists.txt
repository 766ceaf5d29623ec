# geodesic: added with its stage
