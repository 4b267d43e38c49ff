// The BVH (host build, host and GLSL traversal) against brute force on random triangle soups.
#include <algorithm>
#include <functional>
#include <random>

#include "scene/bvh.h"
#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "eval/ray_queries.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

struct Soup {
  std::vector<gpu::TriangleGeometry> triangles;
  std::vector<gpu::RayQuery> rays;
};

// Triangles of mixed sizes in the unit cube; rays between random points, some axis-aligned (zero
// direction components exercise the slab test's inf handling), some with unbounded tMax.
Soup makeSoup(uint32_t seed, size_t triangleCount, size_t rayCount) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  auto point = [&] { return glm::vec3(u(rng), u(rng), u(rng)); };
  Soup soup;
  for (size_t i = 0; i < triangleCount; ++i) {
    glm::vec3 c = point();
    float size = i % 10 == 0 ? 0.5f : 0.05f;
    soup.triangles.push_back(makeTriangleGeometry(c + (point() - 0.5f) * size, c + (point() - 0.5f) * size,
                                                  c + (point() - 0.5f) * size));
  }
  for (size_t i = 0; i < rayCount; ++i) {
    glm::vec3 a = point() * 1.4f - 0.2f, b = point() * 1.4f - 0.2f;
    if (i % 7 == 0) b = a + glm::vec3(0, 0, 1);  // axis-aligned
    if (i % 11 == 0) b = a + glm::vec3(1, 0, 0);
    glm::vec3 d = glm::normalize(b - a);
    float tMax = i % 3 == 0 ? INFINITY : glm::length(b - a);
    soup.rays.push_back({a, tMax, d, 0});
  }
  return soup;
}

HostHit bruteForce(const std::vector<gpu::TriangleGeometry>& ordered, const gpu::RayQuery& ray) {
  HostHit best;
  float closest = ray.tMax;
  for (uint32_t i = 0; i < ordered.size(); ++i) {
    float t;
    if (intersectTriangle(ordered[i], ray.origin, ray.direction, closest, t)) closest = t, best = {t, i};
  }
  return best;
}

bool sameHit(float a, float b) { return (a < 0 && b < 0) || std::abs(a - b) <= 1e-4f * std::max(1.0f, std::abs(b)); }

// Axis-aligned triangles: a third flat in z (all at z = 0.5: every box of their subtrees is flat), a
// third in x, the rest in y at a few levels; rays parallel to the axes, and rays along triangles' edges
// (from beyond one vertex through the other). All moved by `offset` after scaling by `scale`.
Soup makeDegenerateSoup(uint32_t seed, size_t triangleCount, size_t rayCount, glm::vec3 offset, float scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  auto place = [&](glm::vec3 p) { return p * scale + offset; };
  Soup soup;
  for (size_t i = 0; i < triangleCount; ++i) {
    int axis = int(i % 3);
    float level = axis == 0 ? 0.5f : float(int(u(rng) * 4)) / 4;
    glm::vec3 c(u(rng), u(rng), u(rng));
    c[2 - axis] = level;
    glm::vec3 a = c, b = c, d = c;
    int s = (2 - axis + 1) % 3, t = (2 - axis + 2) % 3;  // the two axes in the triangle's plane
    b[s] += 0.05f;
    d[t] += 0.05f;
    soup.triangles.push_back(makeTriangleGeometry(place(a), place(b), place(d)));
  }
  for (size_t i = 0; i < rayCount; ++i) {
    glm::vec3 from, to;
    if (i % 2 == 0) {  // axis-parallel, through the unit cube
      from = glm::vec3(u(rng), u(rng), u(rng));
      int axis = int(i / 2 % 3);
      from[axis] = -0.5f;
      to = from;
      to[axis] = 1.5f;
    } else {  // along an edge of a triangle, from beyond its first vertex
      const gpu::TriangleGeometry& tri = soup.triangles[i % soup.triangles.size()];
      glm::vec3 v0 = (tri.v0 - offset) / scale, v1 = (tri.v0 + tri.edge1 - offset) / scale;
      from = v0 - (v1 - v0) * 2.0f;
      to = v1 + (v1 - v0) * 2.0f;
    }
    glm::vec3 a = place(from), b = place(to);
    soup.rays.push_back({a, i % 3 == 0 ? INFINITY : glm::length(b - a), glm::normalize(b - a), 0});
  }
  return soup;
}

TEST(Bvh, HostTraversalMatchesBruteForce) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    Soup soup = makeSoup(seed, 2000, 3000);
    Bvh bvh = buildBvh(soup.triangles);
    auto ordered = reorderTriangles(bvh, soup.triangles);
    EXPECT_LE(bvh.depth, kMaxBvhDepth);
    size_t hits = 0;
    for (const auto& ray : soup.rays) {
      HostHit expected = bruteForce(ordered, ray), closest, any;
      bool hit = traceHost(bvh, ordered, ray.origin, ray.direction, ray.tMax, false, closest);
      bool occluded = traceHost(bvh, ordered, ray.origin, ray.direction, ray.tMax, true, any);
      ASSERT_EQ(hit, expected.triangle != gpu::NO_LIGHT);
      ASSERT_EQ(occluded, hit);
      ASSERT_TRUE(sameHit(closest.t, expected.t)) << closest.t << " vs " << expected.t;
      hits += hit;
    }
    EXPECT_GT(hits, soup.rays.size() / 10) << "the soup should block a good share of rays";
  }
}

// Every child's quantized box contains the triangles under it, and a leaf's triangles are those of its
// reference: the quantization rounds outward and the implicit child references (scene_types.h) add up.
TEST(Bvh, QuantizedChildBoxesContainTheirTriangles) {
  for (auto [offset, scale] : {std::pair{glm::vec3(0), 1.0f}, {glm::vec3(1e5f, -3e4f, 7e4f), 1.0f}, {glm::vec3(0), 1e-3f}}) {
    Soup soup = makeDegenerateSoup(4, 3000, 1, offset, scale);
    for (const auto& t : makeSoup(6, 1000, 1).triangles)
      soup.triangles.push_back({t.v0 * scale + offset, t.edge1 * scale, t.edge2 * scale});
    Bvh bvh = buildBvh(soup.triangles);
    auto ordered = reorderTriangles(bvh, soup.triangles);
    std::vector<bool> seen(ordered.size());
    size_t outside = 0;
    // Walks the subtree of `reference` inside `box`, marking its triangles.
    std::function<void(uint32_t, const ChildBox&)> walk = [&](uint32_t reference, const ChildBox& box) {
      auto inside = [&](glm::vec3 p) { return glm::all(glm::greaterThanEqual(p, box.lo)) && glm::all(glm::lessThanEqual(p, box.hi)); };
      if (isLeafReference(reference)) {
        for (uint32_t i = leafFirst(reference); i < leafFirst(reference) + leafCount(reference); ++i) {
          const auto& t = ordered[i];
          outside += !inside(t.v0) || !inside(t.v0 + t.edge1) || !inside(t.v0 + t.edge2);
          EXPECT_FALSE(seen[i]) << "triangle " << i << " in two leaves";
          seen[i] = true;
        }
        return;
      }
      for (int child = 0; child < 2; ++child) {
        ChildBox inner = decodeChildBox(bvh.nodes[reference], child);
        walk(childReference(bvh.nodes[reference], reference, child), inner);
      }
    };
    walk(0, ChildBox{glm::vec3(-INFINITY), glm::vec3(INFINITY)});
    EXPECT_EQ(outside, 0u) << "offset " << offset.x << ", scale " << scale;
    EXPECT_EQ(size_t(std::count(seen.begin(), seen.end(), true)), ordered.size());
  }
}

// No triangles, one, and a few: a root that is a single leaf gets an empty second child (scene_types.h).
TEST(Bvh, TreesOfOneLeafAreTraversed) {
  for (size_t count : {0, 1, 3}) {
    Soup soup = makeSoup(7, count, 500);
    for (auto& t : soup.triangles) t = makeTriangleGeometry({0.5f, -1, -1}, {0.5f, 3, -1}, {0.5f, -1, 3});  // big, x = 0.5
    Bvh bvh = buildBvh(soup.triangles);
    ASSERT_EQ(bvh.nodes.size(), 1u) << count << " triangles";
    auto ordered = reorderTriangles(bvh, soup.triangles);
    size_t hits = 0;
    for (const auto& ray : soup.rays) {
      HostHit expected = bruteForce(ordered, ray), closest;
      bool hit = traceHost(bvh, ordered, ray.origin, ray.direction, ray.tMax, false, closest);
      ASSERT_EQ(hit, expected.triangle != gpu::NO_LIGHT) << count << " triangles";
      hits += hit;
    }
    EXPECT_EQ(hits > 0, count > 0) << count << " triangles";
  }
}

TEST(Bvh, DegenerateInputsStayWithinDepthLimit) {
  // Thousands of identical triangles: SAH finds no split, the builder must still terminate shallowly.
  std::vector<gpu::TriangleGeometry> same(5000, makeTriangleGeometry({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  Bvh bvh = buildBvh(same);
  EXPECT_LE(bvh.depth, kMaxBvhDepth);
  size_t covered = 0;
  for (uint32_t i = 0; i < bvh.nodes.size(); ++i)
    for (int child = 0; child < 2; ++child)
      if (uint32_t reference = childReference(bvh.nodes[i], i, child); isLeafReference(reference)) covered += leafCount(reference);
  EXPECT_EQ(covered, same.size());
}

struct DeviceAgreement {
  size_t hits = 0;        // rays brute force says hit something
  size_t mismatches = 0;  // rays whose device closest hit or any-hit answer differs from brute force
};

class DeviceBvh : public GpuTest {
 protected:
  // The soup as a scene on the device, its rays traced there (closest and any hit) and checked against
  // brute force on the host.
  static GpuScene uploadSoup(const Soup& soup) {
    Scene scene;
    scene.boundsMin = glm::vec3(INFINITY);
    scene.boundsMax = glm::vec3(-INFINITY);
    for (const auto& t : soup.triangles) {
      uint32_t base = uint32_t(scene.vertices.size());
      for (glm::vec3 p : {t.v0, t.v0 + t.edge1, t.v0 + t.edge2}) {
        scene.vertices.push_back({p, {}, {}, {}});
        scene.boundsMin = glm::min(scene.boundsMin, p);
        scene.boundsMax = glm::max(scene.boundsMax, p);
      }
      scene.triangles.push_back({base, base + 1, base + 2});
      scene.triangleMaterials.push_back(0);
    }
    scene.materials.push_back(defaultMaterial());
    return uploadScene(context(), scene);
  }

  DeviceAgreement traceOnDevice(const Soup& soup) {
    GpuScene gpuScene = uploadSoup(soup);
    auto result = traceRayBatch(context(), pipelines(), gpuScene, soup.rays, gpu::RAY_MODE_CLOSEST | gpu::RAY_MODE_ANY);
    DeviceAgreement agreement;
    for (size_t i = 0; i < soup.rays.size(); ++i) {
      HostHit expected = bruteForce(gpuScene.ordered, soup.rays[i]);
      const gpu::RayResult& r = result.results[i];
      bool expectHit = expected.triangle != gpu::NO_LIGHT;
      agreement.hits += expectHit;
      if (expectHit != (r.triangle != gpu::NO_LIGHT) || expectHit != (r.occluded == 1) || !sameHit(r.t, expected.t))
        agreement.mismatches++;
    }
    destroyGpuScene(context(), gpuScene);
    return agreement;
  }
};

// The GLSL traversal (trace_rays.comp) agrees with brute force on the host.
TEST_F(DeviceBvh, ClosestAndAnyHitMatchBruteForce) {
  Soup soup = makeSoup(5, 3000, 4000);
  DeviceAgreement agreement = traceOnDevice(soup);
  EXPECT_GT(agreement.hits, soup.rays.size() / 10);
  // The device may round differently (fma): a ray through an edge can flip. Allow 1 in 1000.
  EXPECT_LE(agreement.mismatches, soup.rays.size() / 1000)
      << agreement.mismatches << " of " << soup.rays.size() << " rays disagree";
}

// The traversal's counted work (a COUNT_WORK pipeline: bench's FMA shares) is the host traversal's, step
// for step: node steps and triangle tests of the same rays, times the operations each takes
// (render_types.h), closest and any hit, summed over every invocation and subgroup of the dispatch.
// Rounding may send a ray grazing a box one step more on one side: within 0.2 % of the whole. The
// closest hits, 300k rays traced 8 times, pass 2^32 within one dispatch: the counter's carry word.
// (More repeats of fewer rays would not do: llvmpipe ends an invocation's loops after 65535 iterations.)
TEST_F(DeviceBvh, CountedTraversalWorkIsTheHostTraversals) {
  Soup soup = makeSoup(9, 3000, 300000);
  GpuScene gpuScene = uploadSoup(soup);
  EXPECT_EQ(traceRayBatch(context(), pipelines(), gpuScene, soup.rays, gpu::RAY_MODE_CLOSEST).countedFlops, 0.0)
      << "counting is off in every render";
  struct Counting {
    Counting() { pipelines().setCountWork(true); }
    ~Counting() { pipelines().setCountWork(false); }
  } counting;
  for (auto [mode, repeat] : {std::pair{gpu::RAY_MODE_CLOSEST, 8u}, {gpu::RAY_MODE_ANY, 1u}}) {
    const double counted = traceRayBatch(context(), pipelines(), gpuScene, soup.rays, mode, repeat).countedFlops;
    TraversalCounts steps;
    for (const auto& ray : soup.rays) {
      HostHit hit;
      traceHost(gpuScene.bvh, gpuScene.ordered, ray.origin, ray.direction, ray.tMax, mode == gpu::RAY_MODE_ANY, hit, &steps);
    }
    const double expected =
        repeat * (double(steps.nodes) * gpu::FLOPS_BVH_NODE + double(steps.triangles) * gpu::FLOPS_BVH_TRIANGLE);
    EXPECT_NEAR(counted, expected, 2e-3 * expected) << "mode " << mode << ", repeat " << repeat;
    if (mode == gpu::RAY_MODE_CLOSEST) {
      EXPECT_GT(counted, 4294967296.0);
    }
  }
  destroyGpuScene(context(), gpuScene);
}

// The quantized boxes (8-bit grids of a node's box, bvh.h) where quantization is hardest: boxes flat on an
// axis (a triangle soup in a plane, walls of a room), a scene 1e5 from the origin and one 1e-3 across,
// axis-parallel rays and rays along the triangles' edges. Every hit brute force finds, the traversal must
// find: on the host exactly, on the device within a few flips of rays that graze an edge.
TEST_F(DeviceBvh, DegenerateInputsMatchBruteForce) {
  for (auto [offset, scale] : {std::pair{glm::vec3(0), 1.0f}, {glm::vec3(1e5f, -3e4f, 7e4f), 1.0f}, {glm::vec3(0), 1e-3f}}) {
    Soup soup = makeDegenerateSoup(11, 1500, 3000, offset, scale);
    Bvh bvh = buildBvh(soup.triangles);
    auto ordered = reorderTriangles(bvh, soup.triangles);
    size_t hostMismatches = 0;
    for (const auto& ray : soup.rays) {
      HostHit expected = bruteForce(ordered, ray), closest;
      bool hit = traceHost(bvh, ordered, ray.origin, ray.direction, ray.tMax, false, closest);
      hostMismatches += hit != (expected.triangle != gpu::NO_LIGHT) || !sameHit(closest.t, expected.t);
    }
    EXPECT_EQ(hostMismatches, 0u) << "offset " << offset.x << ", scale " << scale;
    DeviceAgreement agreement = traceOnDevice(soup);
    EXPECT_GT(agreement.hits, soup.rays.size() / 10) << "offset " << offset.x << ", scale " << scale;
    EXPECT_LE(agreement.mismatches, soup.rays.size() / 200)
        << agreement.mismatches << " of " << soup.rays.size() << " rays disagree; offset " << offset.x << ", scale " << scale;
  }
}

// Rays leaving a surface by the robust offset (bvh.glsl: offsetRayOrigin) must not hit the surface they
// leave, near the origin and far from it, head-on and at grazing angles.
TEST_F(DeviceBvh, OffsetRaysDoNotSelfIntersect) {
  for (float scale : {1.0f, 1000.0f, 100000.0f}) {
    Scene scene;
    glm::vec3 center(0.37f * scale, 0.5f * scale, -0.21f * scale);  // away from the origin: large ulps
    glm::vec3 tilt = glm::normalize(glm::vec3(0.3f, 1, 0.2f));       // not axis-aligned
    glm::vec3 t = glm::normalize(glm::cross(tilt, glm::vec3(1, 0, 0))), b = glm::cross(tilt, t);
    for (glm::vec3 p : {center - (t + b) * scale, center + (t - b) * scale, center + b * scale * 2.0f})
      scene.vertices.push_back({p, {}, {}, {}});
    scene.triangles.push_back({0, 1, 2});
    scene.triangleMaterials.push_back(0);
    scene.materials.push_back(defaultMaterial());
    scene.boundsMin = center - glm::vec3(2 * scale);
    scene.boundsMax = center + glm::vec3(2 * scale);
    GpuScene gpuScene = uploadScene(context(), scene);
    std::vector<gpu::RayQuery> rays;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.4f, 0.4f);
    for (int i = 0; i < 2000; ++i) {
      glm::vec3 target = center + (u(rng) * t + u(rng) * b) * scale;
      float grazing = i % 2 ? 0.02f : 1.0f;  // half the rays arrive at about 1 degree
      glm::vec3 from = target + (tilt * grazing + t * (i % 2 ? 1.0f : 0.2f)) * scale;
      rays.push_back({from, INFINITY, glm::normalize(target - from), 0});
    }
    auto result = traceRayBatch(context(), pipelines(), gpuScene, rays, gpu::RAY_MODE_CLOSEST | gpu::RAY_MODE_REFLECT);
    size_t primaryHits = 0, selfHits = 0;
    for (const auto& r : result.results) {
      primaryHits += r.triangle != gpu::NO_LIGHT;
      selfHits += r.triangle != gpu::NO_LIGHT && r.occluded;
    }
    destroyGpuScene(context(), gpuScene);
    EXPECT_GT(primaryHits, rays.size() * 9 / 10) << "scale " << scale;
    EXPECT_EQ(selfHits, 0u) << "scale " << scale << ": reflected rays hit their own surface";
  }
}

// Centroids whose sum overflows float (coordinates near 3e38) made the bin index int(NaN); coincident
// triangles have no extent to bin.
TEST(Bvh, BvhBuilderSurvivesHugeAndFlatInput) {
  std::vector<gpu::TriangleGeometry> tris;
  for (int i = 0; i < 64; ++i) {
    float x = 3e38f * (i % 2 ? 1 : -1);  // centroids whose sum overflows float
    tris.push_back({{x, float(i), 0}, {-x * 0.5f, 1, 0}, {0, 0, 1}});
  }
  for (int i = 0; i < 64; ++i) tris.push_back({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});  // coincident
  Bvh bvh = buildBvh(tris);
  EXPECT_GT(bvh.nodes.size(), 1u);
  EXPECT_EQ(bvh.triangleOrder.size(), tris.size());
  for (const auto& n : bvh.nodes)
    for (int child = 0; child < 2; ++child) {
      ChildBox box = decodeChildBox(n, child);
      EXPECT_FALSE(glm::any(glm::isnan(box.lo)) || glm::any(glm::isnan(box.hi)));
    }
}

}  // namespace
}  // namespace manylight::test
