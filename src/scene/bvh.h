// Bounding volume hierarchy over triangles: binned SAH build on the host, flattened into the quantized
// BvhNode[] the shaders traverse (shaders/lib/bvh.glsl), plus a host traversal of the same nodes with the
// same semantics, for tests.
#pragma once
#include <glm/glm.hpp>

#include <span>
#include <vector>

#include "shaders/lib/scene_types.h"

namespace manylight {

// The tree never gets deeper than this, so the shaders' fixed traversal stack (BVH_STACK_SIZE = 64 in
// bvh.glsl) cannot overflow: near-first traversal holds at most one entry per level.
constexpr uint32_t kMaxBvhDepth = 64;

// Scenes of at least this many triangles are refused: a leaf reference holds its first triangle in 27 bits.
constexpr uint64_t kMaxBvhTriangles = uint64_t(gpu::BVH_LEAF_FIRST_MASK) + 1;

struct Bvh {
  std::vector<gpu::BvhNode> nodes;        // the interior nodes; nodes[0] is the root
  std::vector<uint32_t> triangleOrder;    // BVH slot -> index of the input triangle
  uint32_t depth = 0;                     // of the tree as built, leaves included
};

// A child's box as the traversal sees it: the quantized bounds decoded (they contain the true box).
struct ChildBox {
  glm::vec3 lo, hi;
};
ChildBox decodeChildBox(const gpu::BvhNode& node, int child);

// The traversal's reference to child 0 or 1 of node `index`: a node index, or a leaf (BVH_LEAF set).
uint32_t childReference(const gpu::BvhNode& node, uint32_t index, int child);

inline bool isLeafReference(uint32_t reference) { return (reference & gpu::BVH_LEAF) != 0; }
inline uint32_t leafFirst(uint32_t reference) { return reference & gpu::BVH_LEAF_FIRST_MASK; }
inline uint32_t leafCount(uint32_t reference) { return (reference & ~gpu::BVH_LEAF) >> gpu::BVH_LEAF_COUNT_SHIFT; }

gpu::TriangleGeometry makeTriangleGeometry(glm::vec3 a, glm::vec3 b, glm::vec3 c);

// Throws std::length_error for kMaxBvhTriangles triangles or more.
Bvh buildBvh(std::span<const gpu::TriangleGeometry> triangles);

// The triangles in BVH order, as the shaders index them.
std::vector<gpu::TriangleGeometry> reorderTriangles(const Bvh& bvh, std::span<const gpu::TriangleGeometry> triangles);

struct HostHit {
  float t = -1;
  uint32_t triangle = gpu::NO_LIGHT;  // BVH slot
};

// Möller–Trumbore, the same test as bvh.glsl.
bool intersectTriangle(const gpu::TriangleGeometry& tri, glm::vec3 origin, glm::vec3 dir, float tMax, float& t);

// The work of a traversal: nodes fetched (each tests both children's boxes) and triangles tested.
struct TraversalCounts {
  uint64_t nodes = 0;
  uint64_t triangles = 0;
};

// Closest hit in (0, tMax), or any hit when anyHit is set; adds its work to `counts` when given.
bool traceHost(const Bvh& bvh, std::span<const gpu::TriangleGeometry> ordered, glm::vec3 origin, glm::vec3 dir,
               float tMax, bool anyHit, HostHit& hit, TraversalCounts* counts = nullptr);

}  // namespace manylight
