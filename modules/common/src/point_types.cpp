// PCL precompiles PCLBase for its own point types only; medskel's stages on MedialPoint clouds
// share this one instantiation.
#include "medskel/common/point_types.h"

#include <pcl/impl/pcl_base.hpp>

template class pcl::PCLBase<medskel::MedialPoint>;
