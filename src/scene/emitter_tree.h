// The emitter tree next-event estimation may draw finite lights through (shaders/lib/emitter_tree.glsl):
// built on the host over the light list's finite lights, top down, each node split at the best of 12
// centroid bins on each axis by pbrt-v4's cost of a cluster (its power x the solid angle its normals and
// emission span x its box's surface area, with a penalty for thin boxes).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "shaders/lib/emitter_tree_types.h"
#include "shaders/lib/scene_types.h"

namespace manylight {

// Emissive triangles, point and spot lights: the lights with a position, which the tree holds. Directional
// lights and the environment are drawn by power alone.
bool isFiniteLight(const gpu::Light& light);

struct EmitterTree {
  std::vector<gpu::EmitterTreeNode> nodes;  // empty without finite lights
  std::vector<glm::uvec2> trails;           // per light of the list; (0, 0) for those outside the tree
  uint32_t depth = 0;                       // nodes on the longest root-to-leaf path
};

// The tree over the finite lights, which must come first in `lights` (buildLightList's order).
// `ordered`, `shading`: the triangles in BVH order, as the lights index them. No deeper than a trail
// holds (EMITTER_TREE_MAX_DEPTH) for any light count.
EmitterTree buildEmitterTree(std::span<const gpu::Light> lights, std::span<const gpu::TriangleGeometry> ordered,
                             std::span<const gpu::TriangleShading> shading, std::span<const gpu::Material> materials);

}  // namespace manylight
