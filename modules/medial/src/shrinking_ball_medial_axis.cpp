#include "medskel/medial/shrinking_ball_medial_axis.h"

#include "medskel/medial/impl/shrinking_ball_medial_axis.hpp"

template class medskel::ShrinkingBallMedialAxis<pcl::PointNormal>;
template class medskel::ShrinkingBallMedialAxis<pcl::PointXYZRGBNormal>;
template class medskel::ShrinkingBallMedialAxis<pcl::PointXYZINormal>;
