#pragma once
#include <vector>

#include "medskel/common/triangle_mesh.h"

namespace pcl {
struct PolygonMesh;  // <pcl/PolygonMesh.h>, for toPolygonMesh(): this header needs no PCL
}

namespace medskel {

/** The surface-skeleton mesh M_S: vertex i is the skeleton point chosen for input vertex i
 *  (Eqn 4), faces are the input's faces, so M_S has the input's connectivity and topology. */
struct SurfaceSkeletonMesh {
  TriangleMesh mesh;
  std::vector<int> source_point;  ///< per vertex: the skeleton point s(v), -1 when filled in
  std::vector<float> importance;  ///< rho of s(v) (0 for filled-in vertices)
  std::vector<float> radius;      ///< ball radius of s(v)

  /** As a pcl::PolygonMesh with vertex fields x y z (importance/radius stay in the vectors). */
  pcl::PolygonMesh toPolygonMesh() const;
};

}  // namespace medskel
