#include "bvh.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace manylight {
namespace {

constexpr int kBins = 16;
constexpr uint32_t kMaxLeafSize = 8;     // forced split above this, whatever SAH says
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

struct Split {
  int axis = -1;
  float position = 0;
  float cost = INFINITY;
};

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
    bvh_.nodes.reserve(2 * boxes_.size());
    bvh_.nodes.push_back({});
    buildNode(0, 0, uint32_t(boxes_.size()), 1);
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

  void makeLeaf(gpu::BvhNode& node, uint32_t first, uint32_t count) {
    node.leftOrFirst = first;
    node.triangleCount = count;
  }

  void buildNode(uint32_t nodeIndex, uint32_t first, uint32_t count, uint32_t depth) {
    Box bounds, centroidBox;
    for (uint32_t i = first; i < first + count; ++i) {
      bounds.grow(boxes_[bvh_.triangleOrder[i]]);
      centroidBox.grow(centroids_[bvh_.triangleOrder[i]]);
    }
    bvh_.nodes[nodeIndex].boundsMin = bounds.lo;
    bvh_.nodes[nodeIndex].boundsMax = bounds.hi;
    bvh_.depth = std::max(bvh_.depth, depth);
    if (count <= 1 || depth >= kMaxBvhDepth) return makeLeaf(bvh_.nodes[nodeIndex], first, count);

    Split split = bestSplit(first, count, centroidBox);
    float leafCost = float(count);
    float splitCost = kTraversalCost + split.cost / std::max(bounds.area(), 1e-30f);
    uint32_t mid;
    if (split.axis >= 0 && (splitCost < leafCost || count > kMaxLeafSize)) {
      auto begin = bvh_.triangleOrder.begin() + first;
      mid = uint32_t(std::partition(begin, begin + count,
                                    [&](uint32_t t) { return centroids_[t][split.axis] < split.position; }) -
                     bvh_.triangleOrder.begin());
    } else if (count > kMaxLeafSize) {
      mid = first + count / 2;  // all centroids coincide: any halving is as good as another
    } else {
      return makeLeaf(bvh_.nodes[nodeIndex], first, count);
    }
    if (mid == first || mid == first + count) mid = first + count / 2;  // float edge case at a bin boundary

    uint32_t left = uint32_t(bvh_.nodes.size());
    bvh_.nodes.push_back({});
    bvh_.nodes.push_back({});
    bvh_.nodes[nodeIndex].leftOrFirst = left;
    bvh_.nodes[nodeIndex].triangleCount = 0;
    buildNode(left, first, mid - first, depth + 1);
    buildNode(left + 1, mid, first + count - mid, depth + 1);
  }

  std::vector<Box> boxes_;
  std::vector<glm::vec3> centroids_;
  Bvh bvh_;
};

float intersectBox(const gpu::BvhNode& n, glm::vec3 invDir, glm::vec3 originTimesInv, float tMax) {
  glm::vec3 t0 = n.boundsMin * invDir - originTimesInv, t1 = n.boundsMax * invDir - originTimesInv;
  glm::vec3 near = glm::min(t0, t1), far = glm::max(t0, t1);
  float enter = std::max(std::max(near.x, near.y), std::max(near.z, 0.0f));
  float leave = std::min(std::min(far.x, far.y), std::min(far.z, tMax));
  return enter <= leave ? enter : INFINITY;
}

}  // namespace

gpu::TriangleGeometry makeTriangleGeometry(glm::vec3 a, glm::vec3 b, glm::vec3 c) { return {a, b - a, c - a}; }

Bvh buildBvh(std::span<const gpu::TriangleGeometry> triangles) { return Builder(triangles).build(); }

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
               float tMax, bool anyHit, HostHit& hit) {
  glm::vec3 safe = glm::mix(dir, glm::vec3(1e-30f), glm::lessThan(glm::abs(dir), glm::vec3(1e-30f)));
  glm::vec3 invDir = 1.0f / safe, originTimesInv = origin * invDir;
  hit = HostHit{};
  float closest = tMax;
  uint32_t stack[kMaxBvhDepth + 4];
  uint32_t size = 0;
  if (intersectBox(bvh.nodes[0], invDir, originTimesInv, tMax) == INFINITY) return false;
  uint32_t node = 0;
  while (true) {
    const gpu::BvhNode& n = bvh.nodes[node];
    if (n.triangleCount > 0) {
      for (uint32_t i = n.leftOrFirst; i < n.leftOrFirst + n.triangleCount; ++i) {
        float t;
        if (intersectTriangle(ordered[i], origin, dir, closest, t)) {
          closest = t;
          hit = {t, i};
          if (anyHit) return true;
        }
      }
    } else {
      uint32_t near = n.leftOrFirst, far = near + 1;
      float tn = intersectBox(bvh.nodes[near], invDir, originTimesInv, closest);
      float tf = intersectBox(bvh.nodes[far], invDir, originTimesInv, closest);
      if (tf < tn) std::swap(tn, tf), std::swap(near, far);
      if (tn != INFINITY) {
        if (tf != INFINITY) stack[size++] = far;
        node = near;
        continue;
      }
    }
    if (size == 0) break;
    node = stack[--size];
  }
  return hit.triangle != gpu::NO_LIGHT;
}

}  // namespace manylight
