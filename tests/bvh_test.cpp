// The BVH (host build, host and GLSL traversal) against brute force on random triangle soups.
#include <random>

#include "bvh.h"
#include "gltf_loader.h"
#include "gpu_scene.h"
#include "ray_queries.h"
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

TEST(Bvh, DegenerateInputsStayWithinDepthLimit) {
  // Thousands of identical triangles: SAH finds no split, the builder must still terminate shallowly.
  std::vector<gpu::TriangleGeometry> same(5000, makeTriangleGeometry({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  Bvh bvh = buildBvh(same);
  EXPECT_LE(bvh.depth, kMaxBvhDepth);
  size_t covered = 0;
  for (auto& n : bvh.nodes)
    for (uint32_t reference : {n.children.x, n.children.y}) covered += isLeafReference(reference) ? leafCount(reference) : 0;
  EXPECT_EQ(covered, same.size());
}

class DeviceBvh : public GpuTest {};

// The GLSL traversal (trace_rays.comp) agrees with brute force on the host.
TEST_F(DeviceBvh, ClosestAndAnyHitMatchBruteForce) {
  Soup soup = makeSoup(5, 3000, 4000);
  Scene scene;
  for (const auto& t : soup.triangles) {
    uint32_t base = uint32_t(scene.vertices.size());
    for (glm::vec3 p : {t.v0, t.v0 + t.edge1, t.v0 + t.edge2}) scene.vertices.push_back({p, {}, {}, {}});
    scene.triangles.push_back({base, base + 1, base + 2});
    scene.triangleMaterials.push_back(0);
  }
  scene.materials.push_back(defaultMaterial());
  scene.boundsMin = glm::vec3(0);
  scene.boundsMax = glm::vec3(1);
  GpuScene gpuScene = uploadScene(context(), scene);
  auto result = traceRayBatch(context(), pipelines(), gpuScene, soup.rays, gpu::RAY_MODE_CLOSEST | gpu::RAY_MODE_ANY);
  size_t mismatches = 0, hits = 0;
  for (size_t i = 0; i < soup.rays.size(); ++i) {
    HostHit expected = bruteForce(gpuScene.ordered, soup.rays[i]);
    const gpu::RayResult& r = result.results[i];
    bool expectHit = expected.triangle != gpu::NO_LIGHT;
    hits += expectHit;
    // The device may round differently (fma): a ray through an edge can flip. Allow 1 in 1000.
    if (expectHit != (r.triangle != gpu::NO_LIGHT) || expectHit != (r.occluded == 1) || !sameHit(r.t, expected.t))
      mismatches++;
  }
  destroyGpuScene(context(), gpuScene);
  EXPECT_GT(hits, soup.rays.size() / 10);
  EXPECT_LE(mismatches, soup.rays.size() / 1000) << mismatches << " of " << soup.rays.size() << " rays disagree";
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
