// Precompiled instantiations of landscape::LandscapeFilter, and of PCL's own base classes for
// the project's point type (PCL precompiles them for its own types only).
#include "landscape/filters/impl/landscape_filter.hpp"

#include <pcl/point_types.h>

#include <pcl/filters/impl/filter.hpp>
#include <pcl/filters/impl/filter_indices.hpp>
#include <pcl/impl/instantiate.hpp>
#include <pcl/impl/pcl_base.hpp>

#include "landscape/core/point_types.h"

template class pcl::PCLBase<landscape::BeamPoint>;
template class pcl::Filter<landscape::BeamPoint>;
template class pcl::FilterIndices<landscape::BeamPoint>;

PCL_INSTANTIATE(LandscapeFilter, (pcl::PointXYZ)(pcl::PointXYZI)(landscape::BeamPoint))
