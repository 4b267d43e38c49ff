// Bounding volume hierarchy over triangles: binned SAH build on the host, flattened into BvhNode[] for
// the shaders (shaders/lib/bvh.glsl), plus a host traversal with the same semantics for tests.
#pragma once
#include <glm/glm.hpp>

#include <span>
#include <vector>

#include "scene_types.h"

namespace manylight {

// The tree never gets deeper than this, so the shaders' fixed traversal stack (BVH_STACK_SIZE = 64 in
// bvh.glsl) cannot overflow: near-first traversal holds at most one entry per level.
constexpr uint32_t kMaxBvhDepth = 60;

struct Bvh {
  std::vector<gpu::BvhNode> nodes;        // nodes[0] is the root
  std::vector<uint32_t> triangleOrder;    // BVH slot -> index of the input triangle
  uint32_t depth = 0;
};

gpu::TriangleGeometry makeTriangleGeometry(glm::vec3 a, glm::vec3 b, glm::vec3 c);

Bvh buildBvh(std::span<const gpu::TriangleGeometry> triangles);

// The triangles in BVH order, as the shaders index them.
std::vector<gpu::TriangleGeometry> reorderTriangles(const Bvh& bvh, std::span<const gpu::TriangleGeometry> triangles);

struct HostHit {
  float t = -1;
  uint32_t triangle = gpu::NO_LIGHT;  // BVH slot
};

// Möller–Trumbore, the same test as bvh.glsl.
bool intersectTriangle(const gpu::TriangleGeometry& tri, glm::vec3 origin, glm::vec3 dir, float tMax, float& t);

// Closest hit in (0, tMax), or any hit when anyHit is set.
bool traceHost(const Bvh& bvh, std::span<const gpu::TriangleGeometry> ordered, glm::vec3 origin, glm::vec3 dir,
               float tMax, bool anyHit, HostHit& hit);

}  // namespace manylight
