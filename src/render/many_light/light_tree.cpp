#include "render/many_light/light_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/packing.hpp>
#include <random>

#include "scene/direction_cone.h"

namespace manylight {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// packing.glsl's unpackDirection: the octahedral unit vector of 2 x snorm16.
glm::vec3 unpackDirection(uint32_t packed) {
  const glm::vec2 e = glm::unpackSnorm2x16(packed);
  glm::vec3 n(e, 1.0f - std::abs(e.x) - std::abs(e.y));
  const float fold = std::max(-n.z, 0.0f);
  n.x -= fold * (n.x >= 0.0f ? 1.0f : -1.0f);
  n.y -= fold * (n.y >= 0.0f ? 1.0f : -1.0f);
  return glm::normalize(n);
}

struct Cluster {
  glm::vec3 lo{INFINITY}, hi{-INFINITY};
  DirectionCone cone;
  double weight = 0;

  void add(const TreeLight& l) {
    lo = glm::min(lo, l.position);
    hi = glm::max(hi, l.position);
    cone = unite(cone, DirectionCone::around(l.normal));
    weight += l.weight;
  }
  void add(const Cluster& c) {
    lo = glm::min(lo, c.lo);
    hi = glm::max(hi, c.hi);
    cone = unite(cone, c.cone);
    weight += c.weight;
  }
  // Walter et al. 2005, section 4.3: I (alpha^2 + c^2 (1 - cos beta)^2), alpha the box's diagonal,
  // beta the cone's half-angle, c the whole light set's diagonal.
  double metric(double scale) const {
    if (weight <= 0) return 0;
    const glm::vec3 d = hi - lo;
    const double orientation = scale * (1.0 - std::cos(double(cone.angle)));
    return weight * (double(glm::dot(d, d)) + orientation * orientation);
  }
};

class Builder {
 public:
  Builder(std::vector<TreeLight>& lights, uint64_t seed) : lights_(lights), seed_(seed ^ 0x11c7c075ull) {}

  std::vector<gpu::LightTreeNode> nodes;
  uint32_t depth = 0;

  // The node over lights [begin, end), which must not be empty.
  uint32_t build(size_t begin, size_t end, uint32_t level) {
    depth = std::max(depth, level + 1);
    const uint32_t index = uint32_t(nodes.size());
    nodes.emplace_back();
    representativeKeys_.emplace_back();
    Cluster all;
    for (size_t i = begin; i < end; ++i) all.add(lights_[i]);
    if (end - begin == 1) {
      setLeaf(index, lights_[begin]);
      return index;
    }
    const size_t middle = split(begin, end, all, level);
    const uint32_t left = build(begin, middle, level + 1);
    const uint32_t right = build(middle, end, level + 1);
    join(index, left, right);
    return index;
  }

  // A node over two subtrees already built.
  uint32_t joinRoots(uint32_t left, uint32_t right) {
    const uint32_t index = uint32_t(nodes.size());
    nodes.emplace_back();
    representativeKeys_.emplace_back();
    join(index, left, right);
    return index;
  }

 private:
  static constexpr int kBins = 12;
  // Binned splits may peel a few lights off at a time (lights spaced ever farther apart along a line):
  // below this depth, medians, so that no tree is deeper than this plus log2(lights).
  static constexpr uint32_t kMaxBinnedLevels = 40;

  void setLeaf(uint32_t index, const TreeLight& l) {
    gpu::LightTreeNode& n = nodes[index];
    n.boundsMin = n.boundsMax = l.position;
    n.left = gpu::LIGHT_TREE_LEAF;
    n.right = l.index;
    n.coneAxis = l.normal;
    n.coneCos = 1.0f;
    n.diffuseBound = l.diffuseBound;
    n.specularBound = l.specularBound;
    n.specularTail = l.specularTail;
    n.mirrorAxis = l.mirror;
    n.mirrorCos = 1.0f;
    n.weight = l.weight;
    n.representative = l.index;
    representativeKeys_[index] = l.key;
  }

  void join(uint32_t index, uint32_t left, uint32_t right) {
    const gpu::LightTreeNode a = nodes[left], b = nodes[right];
    gpu::LightTreeNode& n = nodes[index];
    n.boundsMin = glm::min(a.boundsMin, b.boundsMin);
    n.boundsMax = glm::max(a.boundsMax, b.boundsMax);
    n.left = left;
    n.right = right;
    const DirectionCone cone = unite(nodeCone(a), nodeCone(b));
    n.coneAxis = cone.axis;
    n.coneCos = cone.angle >= kPi ? -1.0f : std::cos(cone.angle);
    n.diffuseBound = a.diffuseBound + b.diffuseBound;
    n.specularBound = a.specularBound + b.specularBound;
    n.specularTail = a.specularTail + b.specularTail;
    const DirectionCone mirrors = unite(mirrorCone(a), mirrorCone(b));
    n.mirrorAxis = mirrors.empty ? glm::vec3(0.0f, 0.0f, 1.0f) : mirrors.axis;
    n.mirrorCos = mirrors.empty ? 1.0f : std::cos(mirrors.angle);
    n.weight = a.weight + b.weight;
    // The representative of a cluster is one of its lights with probability weight_i / weight: the
    // children's, drawn by their weights.
    const double pLeft = double(a.weight) / std::max(double(a.weight) + double(b.weight), 1e-300);
    const bool takeLeft = unitHash(representativeKeys_[left], representativeKeys_[right]) < pLeft;
    n.representative = takeLeft ? a.representative : b.representative;
    representativeKeys_[index] = takeLeft ? representativeKeys_[left] : representativeKeys_[right];
  }

  // Of the lights with a specular lobe: none, an empty cone.
  static DirectionCone mirrorCone(const gpu::LightTreeNode& n) {
    if (!(glm::max(n.specularBound.x, glm::max(n.specularBound.y, n.specularBound.z)) > 0.0f)) return DirectionCone{};
    return DirectionCone::around(n.mirrorAxis, std::acos(std::clamp(n.mirrorCos, -1.0f, 1.0f)));
  }

  static DirectionCone nodeCone(const gpu::LightTreeNode& n) {
    return DirectionCone::around(n.coneAxis, n.coneCos <= -1.0f ? kPi : std::acos(std::clamp(n.coneCos, -1.0f, 1.0f)));
  }

  // Where [begin, end) splits: the cheapest bin boundary on any axis, or the middle of the longest axis
  // where every light falls in one bin (coincident lights).
  size_t split(size_t begin, size_t end, const Cluster& all, uint32_t level) {
    const glm::vec3 lo = all.lo, hi = all.hi;
    if (level >= kMaxBinnedLevels) return splitAtMedian(begin, end, all);
    const double scale = glm::length(hi - lo);
    double bestCost = INFINITY;
    int bestAxis = -1, bestBin = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const float extent = hi[axis] - lo[axis];
      if (!(extent > 0.0f)) continue;
      std::array<Cluster, kBins> bins;
      for (size_t i = begin; i < end; ++i) bins[binOf(lights_[i], axis, lo[axis], extent)].add(lights_[i]);
      std::array<Cluster, kBins> below;  // below[b]: bins [0, b]
      Cluster running;
      for (int b = 0; b < kBins; ++b) running.add(bins[b]), below[b] = running;
      Cluster above;
      for (int b = kBins - 1; b > 0; --b) {
        above.add(bins[b]);
        const double cost = below[b - 1].metric(scale) + above.metric(scale);
        const bool bothSides = below[b - 1].lo.x <= below[b - 1].hi.x && above.lo.x <= above.hi.x;
        if (bothSides && cost < bestCost) bestCost = cost, bestAxis = axis, bestBin = b;
      }
    }
    if (bestAxis < 0) return begin + (end - begin) / 2;  // every light at one point
    auto first = lights_.begin() + std::ptrdiff_t(begin), last = lights_.begin() + std::ptrdiff_t(end);
    const float axisLo = lo[bestAxis], extent = hi[bestAxis] - lo[bestAxis];
    auto middle = std::stable_partition(first, last, [&](const TreeLight& l) { return binOf(l, bestAxis, axisLo, extent) < bestBin; });
    return size_t(middle - lights_.begin());
  }

  // Half the lights on each side of the longest axis' median: depth log2(n) from here on.
  size_t splitAtMedian(size_t begin, size_t end, const Cluster& all) {
    const glm::vec3 d = all.hi - all.lo;
    const int axis = d.x >= d.y && d.x >= d.z ? 0 : (d.y >= d.z ? 1 : 2);
    const size_t middle = begin + (end - begin) / 2;
    std::nth_element(lights_.begin() + std::ptrdiff_t(begin), lights_.begin() + std::ptrdiff_t(middle),
                     lights_.begin() + std::ptrdiff_t(end),
                     [axis](const TreeLight& a, const TreeLight& b) { return a.position[axis] < b.position[axis]; });
    return middle;
  }

  static int binOf(const TreeLight& l, int axis, float lo, float extent) {
    return std::clamp(int(float(kBins) * (l.position[axis] - lo) / extent), 0, kBins - 1);
  }

  // A number in [0, 1) of the seed and two keys (splitmix64's finaliser).
  double unitHash(uint32_t a, uint32_t b) const {
    uint64_t z = seed_ ^ (uint64_t(a) << 32 | b);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return double(z >> 11) * 0x1.0p-53;
  }

  std::vector<TreeLight>& lights_;
  const uint64_t seed_;
  std::vector<uint32_t> representativeKeys_;  // per node: its representative's key
};

// light_cuts.glsl's fresnelBound: Schlick's F of brdf.glsl for any direction of the upper hemisphere
// against one at cos_theta (v.h >= cos((theta + pi / 2) / 2)).
glm::vec3 fresnelBound(glm::vec3 baseColor, float metallic, glm::vec3 specularColor, float specular, float cosTheta) {
  const float vh = std::cos(0.5f * (std::acos(std::clamp(cosTheta, 0.0f, 1.0f)) + 0.5f * kPi));
  const float t = 1.0f - vh, t5 = t * t * t * t * t;
  const glm::vec3 f0 = glm::min(0.04f * specularColor, glm::vec3(1.0f)) * specular;  // brdf.glsl's dielectricF0
  const glm::vec3 dielectric = f0 + (glm::vec3(specular) - f0) * t5;
  const glm::vec3 metal = baseColor + (glm::vec3(1.0f) - baseColor) * t5;
  return glm::mix(dielectric, metal, metallic);
}

}  // namespace

TreeLight treeLight(const gpu::LightRecord& r, uint32_t index, bool specularLobe, bool diffuseEmission) {
  TreeLight l;
  l.position = r.position;
  l.normal = r.normal;
  l.index = index;
  l.key = r.key;
  l.caustic = (r.key & gpu::LIGHT_KEY_CAUSTIC) != 0;
  const glm::vec3 flux = glm::max(r.flux, glm::vec3(0.0f));
  l.weight = flux.x + flux.y + flux.z;
  const glm::vec2 baseRG = glm::unpackUnorm2x16(r.baseColorRG), baseBMetallic = glm::unpackUnorm2x16(r.baseColorBMetallic);
  const glm::vec2 specularRG = glm::unpackHalf2x16(r.specularColorRG), specularB = glm::unpackHalf2x16(r.specularColorBSpecular);
  const glm::vec3 baseColor(baseRG, baseBMetallic.x);
  const float metallic = specularLobe ? baseBMetallic.y : 0.0f;
  // A light lit from below its shading horizon emits nothing (evalBrdf is 0 there).
  const float cosIncident = glm::dot(r.normal, unpackDirection(r.incident));
  if (!(cosIncident > 0.0f)) return l;
  l.diffuseBound = flux * (1.0f - metallic) * baseColor / kPi;
  if (specularLobe && !diffuseEmission) {
    const glm::vec2 alpha = glm::unpackHalf2x16(r.alpha);
    const glm::vec3 fresnel = fresnelBound(baseColor, metallic, glm::vec3(specularRG, specularB.x), specularB.y, cosIncident);
    l.specularBound = flux * fresnel / (4.0f * kPi * alpha.x * alpha.y * cosIncident);
    const float alphaMax = std::max(alpha.x, alpha.y);
    l.specularTail = l.specularBound * (alphaMax * alphaMax) * (alphaMax * alphaMax);
    const glm::vec3 incident = unpackDirection(r.incident);
    l.mirror = glm::normalize(2.0f * glm::dot(r.normal, incident) * r.normal - incident);
  }
  return l;
}

LightTree buildLightTree(std::vector<TreeLight> lights, bool separateCaustics, uint64_t seed) {
  std::erase_if(lights, [](const TreeLight& l) { return !(l.weight > 0.0f); });
  LightTree tree;
  tree.lightCount = uint32_t(lights.size());
  if (lights.empty()) return tree;
  Builder builder(lights, seed);
  // The caustic lights first, so that each kind is one range.
  auto others = separateCaustics ? std::stable_partition(lights.begin(), lights.end(), [](const TreeLight& l) { return l.caustic; })
                                 : lights.begin();
  const size_t caustic = size_t(others - lights.begin());
  if (caustic == 0 || caustic == lights.size()) {
    tree.root = builder.build(0, lights.size(), 0);
    tree.rootWithoutCaustics = caustic == 0 ? tree.root : gpu::LIGHT_TREE_LEAF;
  } else {
    const uint32_t causticRoot = builder.build(0, caustic, 1);
    tree.rootWithoutCaustics = builder.build(caustic, lights.size(), 1);
    tree.root = builder.joinRoots(causticRoot, tree.rootWithoutCaustics);
  }
  tree.depth = builder.depth;
  tree.nodes = std::move(builder.nodes);
  return tree;
}

}  // namespace manylight
