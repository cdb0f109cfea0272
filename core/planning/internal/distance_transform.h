// Exact Euclidean distance transform on cell centres (Felzenszwalb and
// Huttenlocher's lower-envelope method, two separable passes). Pure: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_DISTANCE_TRANSFORM_H_
#define DPNAV_CORE_PLANNING_INTERNAL_DISTANCE_TRANSFORM_H_

#include <cstdint>
#include <vector>

namespace dpnav::planning_internal {

// For every cell, the squared distance (in cells) from its centre to the
// nearest centre of a cell with blocked != 0; +inf when nothing is blocked.
std::vector<double> SquaredDistanceToBlocked(const std::vector<uint8_t>& blocked, int width,
                                             int height);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_DISTANCE_TRANSFORM_H_
