#include "scene/bvh.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace manylight {
namespace {

constexpr int kBins = 16;
constexpr uint32_t kMaxLeafSize = 8;     // forced split above this, whatever SAH says
constexpr uint32_t kMaxSahDepth = kMaxBvhDepth - 24;  // then halving: 2^24 leaves of 8 hold 2^27 triangles
static_assert(gpu::BVH_LEAF_FIRST_MASK + 1 == 8u << 24, "the halving depth must match the triangle limit");
static_assert(kMaxLeafSize < gpu::BVH_CHILD_EMPTY_LEAF, "a leaf's count must fit its node's 4 bits");
constexpr float kTraversalCost = 1.0f;   // relative to one triangle test

struct Box {
  glm::vec3 lo{INFINITY}, hi{-INFINITY};
  void grow(glm::vec3 p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  void grow(const Box& b) { lo = glm::min(lo, b.lo); hi = glm::max(hi, b.hi); }
  float area() const {
    glm::vec3 d = hi - lo;
    return d.x < 0 ? 0 : 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
  }
};

// A node of the tree as built, before quantization. Interior: children at leftOrFirst and leftOrFirst + 1.
// Leaf: triangleCount > 0 triangles from leftOrFirst (BVH order); an empty tree is one leaf of none.
struct BuildNode {
  Box bounds;
  uint32_t leftOrFirst = 0;
  uint32_t triangleCount = 0;
};

struct Split {
  int axis = -1;
  float position = 0;
  float cost = INFINITY;
};

// A grid coordinate decoded as the shaders decode it: the product is exact (a byte times a power of two),
// so there is one rounding, whether or not the compiler fuses it into an fma.
float gridCoordinate(uint32_t q, float origin, float step) { return origin + float(q) * step; }

// The least exponent e (a normal float's, -126..127) whose grid of 255 steps of 2^e from lo reaches hi in
// float arithmetic. An infinite extent (coordinates near FLT_MAX) takes 2^127: 255 steps overflow to inf.
int gridExponent(float lo, float hi) {
  float extent = hi - lo;
  if (!(extent > 0)) return -126;
  int e = 127;
  if (std::isfinite(extent)) {
    std::frexp(extent / 255.0f, &e);  // extent / 255 < 2^e
    e = std::clamp(e - 1, -126, 127);
  }
  while (e < 127 && !(gridCoordinate(255, lo, std::ldexp(1.0f, e)) >= hi)) ++e;
  return e;
}

// The largest grid byte at or below `value`, and the least at or above it (the node's grid holds both).
uint32_t quantizeDown(float value, float origin, float step) {
  float q = std::floor((value - origin) / step);
  uint32_t byte = q > 0 ? uint32_t(std::min(q, 255.0f)) : 0;
  while (byte > 0 && gridCoordinate(byte, origin, step) > value) --byte;
  return byte;
}
uint32_t quantizeUp(float value, float origin, float step) {
  float q = std::ceil((value - origin) / step);
  uint32_t byte = q > 0 ? uint32_t(std::min(q, 255.0f)) : 0;
  while (byte < 255 && gridCoordinate(byte, origin, step) < value) ++byte;
  return byte;
}

class Builder {
 public:
  explicit Builder(std::span<const gpu::TriangleGeometry> tris) {
    for (const auto& t : tris) {
      Box b;
      b.grow(t.v0);
      b.grow(t.v0 + t.edge1);
      b.grow(t.v0 + t.edge2);
      boxes_.push_back(b);
      centroids_.push_back(b.lo * 0.5f + b.hi * 0.5f);  // (lo + hi) / 2 overflows for coordinates near FLT_MAX
    }
    bvh_.triangleOrder.resize(tris.size());
    std::iota(bvh_.triangleOrder.begin(), bvh_.triangleOrder.end(), 0u);
  }

  Bvh build() {
    nodes_.reserve(2 * boxes_.size());
    nodes_.push_back({});
    buildNode(0, 0, uint32_t(boxes_.size()), 1);
    quantizeTree();
    return std::move(bvh_);
  }

 private:
  Split bestSplit(uint32_t first, uint32_t count, const Box& centroidBox) const {
    Split best;
    for (int axis = 0; axis < 3; ++axis) {
      float lo = centroidBox.lo[axis], extent = centroidBox.hi[axis] - lo;
      if (!(extent > 0) || !std::isfinite(extent)) continue;  // flat, or too wide for float: no binning
      Box bins[kBins];
      uint32_t counts[kBins] = {};
      float scale = kBins / extent;
      for (uint32_t i = first; i < first + count; ++i) {
        uint32_t t = bvh_.triangleOrder[i];
        float position = (centroids_[t][axis] - lo) * scale;  // in [0, kBins]; NaN never reaches the cast
        int b = position > 0 ? std::min(kBins - 1, int(std::min(position, float(kBins)))) : 0;
        bins[b].grow(boxes_[t]);
        counts[b]++;
      }
      // Sweep from the right to get the cost of every "left of boundary b" split.
      float rightArea[kBins];
      uint32_t rightCount[kBins];
      Box acc;
      uint32_t n = 0;
      for (int b = kBins - 1; b > 0; --b) {
        acc.grow(bins[b]);
        n += counts[b];
        rightArea[b] = acc.area();
        rightCount[b] = n;
      }
      acc = Box{};
      n = 0;
      for (int b = 1; b < kBins; ++b) {
        acc.grow(bins[b - 1]);
        n += counts[b - 1];
        if (n == 0 || rightCount[b] == 0) continue;
        float cost = acc.area() * n + rightArea[b] * rightCount[b];
        if (cost < best.cost) best = {axis, lo + b / scale, cost};
      }
    }
    return best;
  }

  void makeLeaf(BuildNode& node, uint32_t first, uint32_t count) {
    node.leftOrFirst = first;
    node.triangleCount = count;
  }

  void buildNode(uint32_t nodeIndex, uint32_t first, uint32_t count, uint32_t depth) {
    Box bounds, centroidBox;
    for (uint32_t i = first; i < first + count; ++i) {
      bounds.grow(boxes_[bvh_.triangleOrder[i]]);
      centroidBox.grow(centroids_[bvh_.triangleOrder[i]]);
    }
    nodes_[nodeIndex].bounds = bounds;
    bvh_.depth = std::max(bvh_.depth, depth);
    if (count <= 1 || (depth >= kMaxSahDepth && count <= kMaxLeafSize)) return makeLeaf(nodes_[nodeIndex], first, count);

    // Below kMaxSahDepth, halving: fewer than 2^27 triangles reach leaves of <= 8 within kMaxBvhDepth.
    Split split = depth < kMaxSahDepth ? bestSplit(first, count, centroidBox) : Split{};
    float leafCost = float(count);
    float splitCost = kTraversalCost + split.cost / std::max(bounds.area(), 1e-30f);
    uint32_t mid;
    if (split.axis >= 0 && (splitCost < leafCost || count > kMaxLeafSize)) {
      auto begin = bvh_.triangleOrder.begin() + first;
      mid = uint32_t(std::partition(begin, begin + count,
                                    [&](uint32_t t) { return centroids_[t][split.axis] < split.position; }) -
                     bvh_.triangleOrder.begin());
    } else if (count > kMaxLeafSize) {
      mid = first + count / 2;  // all centroids coincide, or too deep for SAH: any halving will do
    } else {
      return makeLeaf(nodes_[nodeIndex], first, count);
    }
    if (mid == first || mid == first + count) mid = first + count / 2;  // float edge case at a bin boundary

    uint32_t left = uint32_t(nodes_.size());
    nodes_.push_back({});
    nodes_.push_back({});
    nodes_[nodeIndex].leftOrFirst = left;
    nodes_[nodeIndex].triangleCount = 0;
    buildNode(left, first, mid - first, depth + 1);
    buildNode(left + 1, mid, first + count - mid, depth + 1);
  }

  // The traversal's nodes: one per interior node of the built tree, in depth-first order from the root
  // (an interior child 0 is the next node), each holding its children's quantized boxes. A tree that is a
  // single leaf gets a root whose second child is an empty leaf.
  void quantizeTree() {
    const BuildNode& root = nodes_[0];
    if (root.triangleCount > 0 || root.leftOrFirst == 0) {
      uint32_t kind = root.triangleCount > 0 ? root.triangleCount : gpu::BVH_CHILD_EMPTY_LEAF;
      bvh_.nodes.push_back(quantizeNode(root.bounds, root.bounds, root.bounds, kind, gpu::BVH_CHILD_EMPTY_LEAF,
                                        root.leftOrFirst));
      return;
    }
    quantizeInterior(0);
  }

  // Appends the node for interior build node `index` and those below it; returns its index.
  uint32_t quantizeInterior(uint32_t index) {
    uint32_t self = uint32_t(bvh_.nodes.size());
    bvh_.nodes.push_back({});
    const uint32_t left = nodes_[index].leftOrFirst;
    const BuildNode& a = nodes_[left];
    const BuildNode& b = nodes_[left + 1];
    uint32_t childWord;
    if (a.triangleCount > 0 && b.triangleCount > 0) {
      childWord = a.leftOrFirst;  // b's triangles follow a's: the builder split one range at `mid`
    } else if (a.triangleCount > 0) {
      quantizeInterior(left + 1);
      childWord = a.leftOrFirst;
    } else if (b.triangleCount > 0) {
      quantizeInterior(left);
      childWord = b.leftOrFirst;
    } else {
      quantizeInterior(left);
      childWord = quantizeInterior(left + 1);
    }
    bvh_.nodes[self] = quantizeNode(nodes_[index].bounds, a.bounds, b.bounds, a.triangleCount, b.triangleCount, childWord);
    return self;
  }

  // kindA and kindB: BVH_CHILD_INTERIOR (0), a leaf's triangle count, or BVH_CHILD_EMPTY_LEAF.
  static gpu::BvhNode quantizeNode(const Box& bounds, const Box& a, const Box& b, uint32_t kindA, uint32_t kindB,
                                   uint32_t childWord) {
    gpu::BvhNode out{};
    bool empty = !(bounds.lo.x <= bounds.hi.x);  // a tree of no triangles: any grid will do
    out.origin = empty ? glm::vec3(0) : bounds.lo;
    out.grid = kindA << 24 | kindB << 28;
    out.childWord = childWord;
    for (int axis = 0; axis < 3; ++axis) {
      int exponent = empty ? -126 : gridExponent(bounds.lo[axis], bounds.hi[axis]);
      out.grid |= uint32_t(exponent + 127) << (8 * axis);
      float origin = out.origin[axis], step = std::ldexp(1.0f, exponent);
      uint32_t bytes[4] = {0, 0, 0, 0};
      if (!empty)
        for (int child = 0; child < 2; ++child) {
          const Box& box = child == 0 ? a : b;
          bytes[2 * child] = quantizeDown(box.lo[axis], origin, step);
          bytes[2 * child + 1] = quantizeUp(box.hi[axis], origin, step);
        }
      out.quantizedBounds[axis] = bytes[0] | bytes[1] << 8 | bytes[2] << 16 | bytes[3] << 24;
    }
    return out;
  }

  std::vector<Box> boxes_;
  std::vector<glm::vec3> centroids_;
  std::vector<BuildNode> nodes_;
  Bvh bvh_;
};

// As bvh.glsl's SlabRay: on an axis the ray does not move along, the slab holds all of it or none.
struct SlabRay {
  glm::vec3 origin, invDir, originTimesInv;
  glm::bvec3 parallel;
};

SlabRay makeSlabRay(glm::vec3 origin, glm::vec3 dir) {
  glm::bvec3 parallel = glm::lessThan(glm::abs(dir), glm::vec3(1e-30f));
  glm::vec3 invDir = glm::mix(1.0f / dir, glm::vec3(0), parallel);
  return {origin, invDir, origin * invDir, parallel};
}

float intersectBox(const ChildBox& box, const SlabRay& ray, float tMax) {
  glm::vec3 t0 = box.lo * ray.invDir - ray.originTimesInv, t1 = box.hi * ray.invDir - ray.originTimesInv;
  glm::vec3 near = glm::min(t0, t1), far = glm::max(t0, t1);
  for (int axis = 0; axis < 3; ++axis)
    if (ray.parallel[axis]) {
      bool outside = ray.origin[axis] < box.lo[axis] || ray.origin[axis] > box.hi[axis];
      near[axis] = outside ? INFINITY : -INFINITY;
      far[axis] = INFINITY;
    }
  float enter = std::max(std::max(near.x, near.y), std::max(near.z, 0.0f));
  float leave = std::min(std::min(far.x, far.y), std::min(far.z, tMax));
  return enter <= leave ? enter : INFINITY;
}

}  // namespace

gpu::TriangleGeometry makeTriangleGeometry(glm::vec3 a, glm::vec3 b, glm::vec3 c) { return {a, b - a, c - a}; }

ChildBox decodeChildBox(const gpu::BvhNode& node, int child) {
  ChildBox box;
  for (int axis = 0; axis < 3; ++axis) {
    float step = std::ldexp(1.0f, int((node.grid >> (8 * axis)) & 0xff) - 127);
    uint32_t bytes = node.quantizedBounds[axis] >> (16 * child);
    box.lo[axis] = gridCoordinate(bytes & 0xff, node.origin[axis], step);
    box.hi[axis] = gridCoordinate((bytes >> 8) & 0xff, node.origin[axis], step);
  }
  return box;
}

uint32_t childReference(const gpu::BvhNode& node, uint32_t index, int child) {
  uint32_t kind0 = (node.grid >> 24) & 15, kind = child == 0 ? kind0 : node.grid >> 28;
  if (kind == gpu::BVH_CHILD_INTERIOR) return child == 0 || kind0 != gpu::BVH_CHILD_INTERIOR ? index + 1 : node.childWord;
  uint32_t first = child == 1 && kind0 != gpu::BVH_CHILD_INTERIOR ? node.childWord + kind0 : node.childWord;
  uint32_t count = kind == gpu::BVH_CHILD_EMPTY_LEAF ? 0 : kind;
  return gpu::BVH_LEAF | count << gpu::BVH_LEAF_COUNT_SHIFT | (first & gpu::BVH_LEAF_FIRST_MASK);
}

Bvh buildBvh(std::span<const gpu::TriangleGeometry> triangles) {
  if (triangles.size() >= kMaxBvhTriangles)
    throw std::length_error(std::to_string(triangles.size()) + " triangles: the BVH addresses fewer than " +
                            std::to_string(kMaxBvhTriangles));
  return Builder(triangles).build();
}

std::vector<gpu::TriangleGeometry> reorderTriangles(const Bvh& bvh, std::span<const gpu::TriangleGeometry> triangles) {
  std::vector<gpu::TriangleGeometry> ordered;
  ordered.reserve(triangles.size());
  for (uint32_t t : bvh.triangleOrder) ordered.push_back(triangles[t]);
  return ordered;
}

bool intersectTriangle(const gpu::TriangleGeometry& tri, glm::vec3 origin, glm::vec3 dir, float tMax, float& t) {
  glm::vec3 p = glm::cross(dir, tri.edge2);
  float invDet = 1.0f / glm::dot(tri.edge1, p);
  glm::vec3 s = origin - tri.v0;
  float u = glm::dot(s, p) * invDet;
  if (!(u >= 0 && u <= 1)) return false;
  glm::vec3 q = glm::cross(s, tri.edge1);
  float v = glm::dot(dir, q) * invDet;
  if (!(v >= 0 && u + v <= 1)) return false;
  t = glm::dot(tri.edge2, q) * invDet;
  return t > 0 && t < tMax;
}

bool traceHost(const Bvh& bvh, std::span<const gpu::TriangleGeometry> ordered, glm::vec3 origin, glm::vec3 dir,
               float tMax, bool anyHit, HostHit& hit, TraversalCounts* counts) {
  SlabRay slabRay = makeSlabRay(origin, dir);
  hit = HostHit{};
  float closest = tMax;
  uint32_t stack[kMaxBvhDepth + 4];
  uint32_t size = 0;
  uint32_t reference = 0;  // the root
  while (true) {
    if (isLeafReference(reference)) {
      for (uint32_t i = leafFirst(reference); i < leafFirst(reference) + leafCount(reference); ++i) {
        if (counts) counts->triangles++;
        float t;
        if (intersectTriangle(ordered[i], origin, dir, closest, t)) {
          closest = t;
          hit = {t, i};
          if (anyHit) return true;
        }
      }
    } else {
      const gpu::BvhNode& n = bvh.nodes[reference];
      if (counts) counts->nodes++;
      uint32_t near = childReference(n, reference, 0), far = childReference(n, reference, 1);
      float tn = intersectBox(decodeChildBox(n, 0), slabRay, closest);
      float tf = intersectBox(decodeChildBox(n, 1), slabRay, closest);
      if (tf < tn) std::swap(tn, tf), std::swap(near, far);
      if (tn != INFINITY) {
        if (tf != INFINITY) stack[size++] = far;
        reference = near;
        continue;
      }
    }
    if (size == 0) break;
    reference = stack[--size];
  }
  return hit.triangle != gpu::NO_LIGHT;
}

}  // namespace manylight
