// For virtual spherical lights (Hasan, Krivanek, Walter & Bala 2009): each light's sphere has
// the radius of the distance to its k-th nearest light. Found on the host with a k-d tree (n log n), with
// no device; stages_test records the time a million lights take.
#pragma once
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace manylight {

// distance[i] = the distance from points[i] to its k-th nearest other point (k >= 1); where fewer than k
// others exist, to the farthest of them (0 for a single point). Coincident points are at distance 0.
std::vector<float> kthNearestDistance(const std::vector<glm::vec3>& points, uint32_t k);

}  // namespace manylight
