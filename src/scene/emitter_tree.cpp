#include "scene/emitter_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "scene/direction_cone.h"

namespace manylight {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// What a node bounds (pbrt-v4's LightBounds), kept with angles while building.
struct EmitterBounds {
  glm::vec3 lo{INFINITY}, hi{-INFINITY};
  float power = 0;
  DirectionCone normals;
  float emissionAngle = 0;  // each light emits within this of its normal
  bool twoSided = false;

  void add(const EmitterBounds& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
    power += b.power;
    normals = unite(normals, b.normals);
    emissionAngle = std::max(emissionAngle, b.emissionAngle);
    twoSided = twoSided || b.twoSided;
  }
  glm::vec3 centroid() const { return 0.5f * (lo + hi); }

  // pbrt-v4's BVHLightSampler::EvaluateCost without its axis factor (split() applies it): power x M_omega
  // (the solid angle the cone of normals, widened by the emission, spans, cosine-weighted) x the box's
  // surface area.
  double cost() const {
    if (!(power > 0)) return 0;
    const double thetaO = normals.angle, thetaE = emissionAngle;
    const double thetaW = std::min(thetaO + thetaE, double(kPi));
    const double sinO = std::sin(thetaO), cosO = std::cos(thetaO);
    const double solidAngle = 2 * kPi * (1 - cosO) +
                              kPi / 2 * (2 * thetaW * sinO - std::cos(thetaO - 2 * thetaW) - 2 * thetaO * sinO + cosO);
    const glm::dvec3 d = glm::dvec3(hi - lo);
    const double area = 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
    const double longest = std::max({d.x, d.y, d.z});
    // Lights along a line still cost their power and length (area 0 would make every such split free).
    return double(power) * solidAngle * std::max(area, 1e-30 * longest * longest + 1e-300);
  }
};

EmitterBounds boundsOf(const gpu::Light& light, std::span<const gpu::TriangleGeometry> ordered,
                       std::span<const gpu::TriangleShading> shading, std::span<const gpu::Material> materials) {
  EmitterBounds b;
  b.power = light.probability;
  if (light.type == gpu::LIGHT_TRIANGLE) {
    const gpu::TriangleGeometry& t = ordered[light.triangle];
    const glm::vec3 v1 = t.v0 + t.edge1, v2 = t.v0 + t.edge2;
    b.lo = glm::min(t.v0, glm::min(v1, v2));
    b.hi = glm::max(t.v0, glm::max(v1, v2));
    b.normals = DirectionCone::around(glm::normalize(glm::cross(t.edge1, t.edge2)));
    b.emissionAngle = 0.5f * kPi;
    b.twoSided = (materials[shading[light.triangle].materialIndex].flags & gpu::MATERIAL_DOUBLE_SIDED) != 0;
    return b;
  }
  b.lo = b.hi = light.position;
  if (light.type == gpu::LIGHT_SPOT) {
    b.normals = DirectionCone::around(light.direction);
    b.emissionAngle = std::acos(std::clamp(light.cosOuter, -1.0f, 1.0f));
  } else {  // a point light: every direction
    b.normals = DirectionCone::around(glm::vec3(0, 0, 1), kPi);
    b.emissionAngle = 0.5f * kPi;
  }
  return b;
}

class Builder {
 public:
  Builder(std::vector<EmitterBounds>& bounds, std::vector<uint32_t>& lights, std::vector<glm::uvec2>& trails)
      : bounds_(bounds), lights_(lights), trails_(trails), maxBinnedLevels_(binnedLevels(lights.size())) {}

  std::vector<gpu::EmitterTreeNode> nodes;
  uint32_t depth = 0;

  // The subtree over lights_[begin, end) (not empty), reached from the root by `trail` (depth bits).
  EmitterBounds build(size_t begin, size_t end, uint32_t level, glm::uvec2 trail) {
    depth = std::max(depth, level + 1);
    if (depth > gpu::EMITTER_TREE_MAX_DEPTH) throw std::logic_error("emitter tree deeper than its trails hold");
    const uint32_t index = uint32_t(nodes.size());
    nodes.emplace_back();
    if (end - begin == 1) {
      const EmitterBounds& b = bounds_[lights_[begin]];
      write(index, b, lights_[begin], gpu::EMITTER_NODE_LEAF);
      trails_[lights_[begin]] = trail;
      return b;
    }
    const size_t middle = split(begin, end, level);
    EmitterBounds all = build(begin, middle, level + 1, trail);
    const uint32_t second = uint32_t(nodes.size());
    glm::uvec2 secondTrail = trail;
    secondTrail[level / 32] |= 1u << (level % 32);
    all.add(build(middle, end, level + 1, secondTrail));
    write(index, all, second, 0);
    return all;
  }

 private:
  static constexpr int kBins = 12;
  // Binned splits may peel a few lights off at a time (lights spaced ever farther apart along a line):
  // below 40 levels, medians, so that no tree is deeper than that plus log2(lights) + 1; fewer binned
  // levels where that would not fit in a trail.
  static uint32_t binnedLevels(size_t lights) {
    uint32_t log2 = 0;
    while ((size_t(1) << log2) < lights) ++log2;
    return std::min<uint32_t>(40, gpu::EMITTER_TREE_MAX_DEPTH - 1 - log2);
  }

  void write(uint32_t index, const EmitterBounds& b, uint32_t child, uint32_t flags) {
    gpu::EmitterTreeNode& n = nodes[index];
    n.boundsMin = b.lo;
    n.boundsMax = b.hi;
    n.power = b.power;
    n.child = child;
    n.axis = b.normals.axis;
    n.cosNormalSpread = b.normals.angle >= kPi ? -1.0f : std::cos(b.normals.angle);
    n.cosEmission = std::cos(b.emissionAngle);
    n.flags = flags | (b.twoSided ? gpu::EMITTER_NODE_TWO_SIDED : 0u);
  }

  // Where [begin, end) splits: the cheapest centroid bin boundary on any axis, else (every centroid in one
  // bin, or deep) the median of the longest axis.
  size_t split(size_t begin, size_t end, uint32_t level) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (size_t i = begin; i < end; ++i) lo = glm::min(lo, centroid(i)), hi = glm::max(hi, centroid(i));
    if (level < maxBinnedLevels_) {
      double bestCost = INFINITY;
      int bestAxis = -1, bestBin = 0;
      glm::vec3 boxLo(INFINITY), boxHi(-INFINITY);
      for (size_t i = begin; i < end; ++i) boxLo = glm::min(boxLo, bounds_[lights_[i]].lo), boxHi = glm::max(boxHi, bounds_[lights_[i]].hi);
      const glm::vec3 box = boxHi - boxLo;
      for (int axis = 0; axis < 3; ++axis) {
        const float extent = hi[axis] - lo[axis];
        if (!(extent > 0.0f)) continue;
        // pbrt-v4's regularisation: splits across a thin side of the node's box cost more.
        const double thinness = double(std::max({box.x, box.y, box.z})) / std::max(double(box[axis]), 1e-30);
        std::array<EmitterBounds, kBins> bins;
        std::array<size_t, kBins> counts{};
        for (size_t i = begin; i < end; ++i) {
          const int b = binOf(centroid(i)[axis], lo[axis], extent);
          bins[b].add(bounds_[lights_[i]]);
          counts[b]++;
        }
        std::array<EmitterBounds, kBins> below;  // below[b]: bins [0, b]
        std::array<size_t, kBins> belowCount{};
        EmitterBounds running;
        size_t runningCount = 0;
        for (int b = 0; b < kBins; ++b) running.add(bins[b]), runningCount += counts[b], below[b] = running, belowCount[b] = runningCount;
        EmitterBounds above;
        for (int b = kBins - 1; b > 0; --b) {
          above.add(bins[b]);
          if (belowCount[b - 1] == 0 || belowCount[b - 1] == end - begin) continue;
          const double cost = thinness * (below[b - 1].cost() + above.cost());
          if (cost < bestCost) bestCost = cost, bestAxis = axis, bestBin = b;
        }
      }
      if (bestAxis >= 0) {
        const float axisLo = lo[bestAxis], extent = hi[bestAxis] - lo[bestAxis];
        auto middle = std::stable_partition(lights_.begin() + std::ptrdiff_t(begin), lights_.begin() + std::ptrdiff_t(end),
                                            [&](uint32_t l) { return binOf(bounds_[l].centroid()[bestAxis], axisLo, extent) < bestBin; });
        return size_t(middle - lights_.begin());
      }
    }
    const glm::vec3 d = hi - lo;
    const int axis = d.x >= d.y && d.x >= d.z ? 0 : (d.y >= d.z ? 1 : 2);
    const size_t middle = begin + (end - begin) / 2;
    std::nth_element(lights_.begin() + std::ptrdiff_t(begin), lights_.begin() + std::ptrdiff_t(middle),
                     lights_.begin() + std::ptrdiff_t(end),
                     [&](uint32_t a, uint32_t b) { return bounds_[a].centroid()[axis] < bounds_[b].centroid()[axis]; });
    return middle;
  }

  glm::vec3 centroid(size_t i) const { return bounds_[lights_[i]].centroid(); }
  static int binOf(float x, float lo, float extent) { return std::clamp(int(float(kBins) * (x - lo) / extent), 0, kBins - 1); }

  std::vector<EmitterBounds>& bounds_;
  std::vector<uint32_t>& lights_;
  std::vector<glm::uvec2>& trails_;
  const uint32_t maxBinnedLevels_;
};

}  // namespace

bool isFiniteLight(const gpu::Light& light) {
  return light.type == gpu::LIGHT_TRIANGLE || light.type == gpu::LIGHT_POINT || light.type == gpu::LIGHT_SPOT;
}

EmitterTree buildEmitterTree(std::span<const gpu::Light> lights, std::span<const gpu::TriangleGeometry> ordered,
                             std::span<const gpu::TriangleShading> shading, std::span<const gpu::Material> materials) {
  EmitterTree tree;
  tree.trails.assign(lights.size(), glm::uvec2(0));
  std::vector<EmitterBounds> bounds;
  std::vector<uint32_t> indices;
  for (uint32_t i = 0; i < lights.size() && isFiniteLight(lights[i]); ++i) {
    bounds.push_back(boundsOf(lights[i], ordered, shading, materials));
    indices.push_back(i);
  }
  if (indices.empty()) return tree;
  Builder builder(bounds, indices, tree.trails);
  builder.build(0, indices.size(), 0, glm::uvec2(0));
  tree.nodes = std::move(builder.nodes);
  tree.depth = builder.depth;
  return tree;
}

}  // namespace manylight
