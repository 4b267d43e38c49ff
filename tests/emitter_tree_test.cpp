// The path tracer's light tree (--light-sampler tree): the emitter tree against its lights (no device),
// and its images against the power sampler's, which draws every light too: the same mean over seeds,
// tile by tile and channel by channel, on a scene with every kind of light (and far from the origin at
// a small scale), and less noise where emitters are many.
#include <cmath>
#include <random>

#include "render/pt/path_tracer.h"
#include "scene/bvh.h"
#include "scene/direction_cone.h"
#include "scene/emitter_tree.h"
#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "scene/scene_lights.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// A light list as buildLightList orders it (finite lights, then the directional one) over triangles of
// two materials, the second double-sided.
struct LightSet {
  std::vector<gpu::Light> lights;
  std::vector<gpu::TriangleGeometry> triangles;
  std::vector<gpu::TriangleShading> shading;
  std::vector<gpu::Material> materials = std::vector<gpu::Material>(2);
  LightSet() { materials[1].flags = gpu::MATERIAL_DOUBLE_SIDED; }

  void addTriangle(glm::vec3 a, glm::vec3 b, glm::vec3 c, float power, bool doubleSided) {
    gpu::Light l{};
    l.type = gpu::LIGHT_TRIANGLE;
    l.triangle = uint32_t(triangles.size());
    l.probability = power;
    triangles.push_back(makeTriangleGeometry(a, b, c));
    gpu::TriangleShading s{};
    s.materialIndex = doubleSided ? 1u : 0u;
    shading.push_back(s);
    lights.push_back(l);
  }
  void addPunctual(uint32_t type, glm::vec3 position, glm::vec3 direction, float cosOuter, float power) {
    gpu::Light l{};
    l.type = type;
    l.position = position;
    l.direction = direction;
    l.cosOuter = cosOuter;
    l.probability = power;
    lights.push_back(l);
  }
  EmitterTree build() const { return buildEmitterTree(lights, triangles, shading, materials); }
};

glm::vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  return glm::normalize(glm::vec3(n(rng), n(rng), n(rng)) + glm::vec3(1e-6f));
}

// Triangles, point and spot lights around `centre` (spread 0: all at one point), one directional last.
LightSet randomSet(uint32_t n, glm::vec3 centre, float spread, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), w(0.01f, 2.0f);
  LightSet set;
  for (uint32_t i = 0; i < n; ++i) {
    const glm::vec3 p = centre + spread * glm::vec3(u(rng), u(rng), u(rng));
    if (i % 7 == 3) set.addPunctual(gpu::LIGHT_POINT, p, {0, 0, -1}, 0.0f, w(rng));
    else if (i % 7 == 5) set.addPunctual(gpu::LIGHT_SPOT, p, randomUnit(rng), std::cos(0.3f + 0.1f * float(i % 5)), w(rng));
    else {
      const float size = spread > 0 ? 0.05f * spread : 1e-3f;
      set.addTriangle(p, p + size * randomUnit(rng), p + size * randomUnit(rng), w(rng), i % 4 == 0);
    }
  }
  set.addPunctual(gpu::LIGHT_DIRECTIONAL, {}, {0, -1, 0}, 0.0f, 1.0f);
  return set;
}

// Each light's own bounds, as the tree must hold them.
struct OwnBounds {
  glm::vec3 lo, hi, normal;
  float emissionAngle;
  bool omni, twoSided;
};
OwnBounds ownBounds(const LightSet& set, uint32_t i) {
  const gpu::Light& l = set.lights[i];
  if (l.type == gpu::LIGHT_TRIANGLE) {
    const gpu::TriangleGeometry& t = set.triangles[l.triangle];
    const glm::vec3 b = t.v0 + t.edge1, c = t.v0 + t.edge2;
    return {glm::min(t.v0, glm::min(b, c)), glm::max(t.v0, glm::max(b, c)), glm::normalize(glm::cross(t.edge1, t.edge2)),
            0.5f * kPi, false, set.shading[l.triangle].materialIndex == 1};
  }
  const bool spot = l.type == gpu::LIGHT_SPOT;
  return {l.position, l.position, l.direction, spot ? std::acos(l.cosOuter) : 0.5f * kPi, !spot, false};
}

// Every finite light in exactly one leaf, its trail leading there; every node holding its lights'
// boxes, normals, emission and power; no node deeper than a trail holds.
void expectTreeHolds(const LightSet& set, const EmitterTree& tree) {
  uint32_t finite = 0;
  while (finite < set.lights.size() && isFiniteLight(set.lights[finite])) ++finite;
  ASSERT_FALSE(tree.nodes.empty());
  EXPECT_LE(tree.depth, gpu::EMITTER_TREE_MAX_DEPTH);
  std::vector<int> leafOf(set.lights.size(), 0);
  // Walk every node with the lights beneath it.
  struct Frame { uint32_t node, level; };
  std::vector<Frame> stack = {{0, 0}};
  std::vector<std::vector<uint32_t>> below(tree.nodes.size());
  std::vector<uint32_t> order;
  while (!stack.empty()) {
    const Frame f = stack.back();
    stack.pop_back();
    order.push_back(f.node);
    const gpu::EmitterTreeNode& n = tree.nodes[f.node];
    ASSERT_LT(f.level, gpu::EMITTER_TREE_MAX_DEPTH);
    if (n.flags & gpu::EMITTER_NODE_LEAF) {
      ASSERT_LT(n.child, finite);
      leafOf[n.child]++;
      below[f.node] = {n.child};
      continue;
    }
    ASSERT_LT(n.child, tree.nodes.size());
    ASSERT_GT(n.child, f.node + 1);
    stack.push_back({f.node + 1, f.level + 1});
    stack.push_back({n.child, f.level + 1});
  }
  for (auto it = order.rbegin(); it != order.rend(); ++it) {  // children before parents
    const gpu::EmitterTreeNode& n = tree.nodes[*it];
    if (!(n.flags & gpu::EMITTER_NODE_LEAF)) {
      below[*it] = below[*it + 1];
      below[*it].insert(below[*it].end(), below[n.child].begin(), below[n.child].end());
    }
    double power = 0;
    for (uint32_t i : below[*it]) {
      const OwnBounds b = ownBounds(set, i);
      power += set.lights[i].probability;
      const float slack = 1e-4f * (1.0f + glm::length(b.hi));
      EXPECT_TRUE(glm::all(glm::lessThanEqual(n.boundsMin, b.lo + slack)) && glm::all(glm::greaterThanEqual(n.boundsMax, b.hi - slack)))
          << "node " << *it << " light " << i;
      if (b.omni) EXPECT_EQ(n.cosNormalSpread, -1.0f) << "node " << *it;
      else EXPECT_GE(glm::dot(n.axis, b.normal), n.cosNormalSpread - 1e-4f) << "node " << *it << " light " << i;
      EXPECT_LE(n.cosEmission, std::cos(b.emissionAngle) + 1e-5f) << "node " << *it;
      if (b.twoSided) EXPECT_TRUE(n.flags & gpu::EMITTER_NODE_TWO_SIDED) << "node " << *it;
    }
    EXPECT_NEAR(n.power, power, 1e-5 * power) << "node " << *it;
  }
  for (uint32_t i = 0; i < set.lights.size(); ++i) {
    EXPECT_EQ(leafOf[i], i < finite ? 1 : 0) << "light " << i;
    if (i >= finite) continue;
    uint32_t node = 0;
    for (uint32_t level = 0; !(tree.nodes[node].flags & gpu::EMITTER_NODE_LEAF); ++level) {
      ASSERT_LT(level, gpu::EMITTER_TREE_MAX_DEPTH);
      const bool second = (tree.trails[i][level / 32] >> (level % 32)) & 1u;
      node = second ? tree.nodes[node].child : node + 1;
    }
    EXPECT_EQ(tree.nodes[node].child, i) << "the trail of light " << i;
  }
}

TEST(EmitterTree, HoldsRandomClusteredAndCoincidentLights) {
  std::mt19937 rng(3);
  for (auto [n, spread] : {std::pair{1u, 1.0f}, {2u, 1.0f}, {500u, 10.0f}, {300u, 1e-3f}, {200u, 0.0f}}) {
    SCOPED_TRACE("lights " + std::to_string(n) + " spread " + std::to_string(spread));
    const LightSet set = randomSet(n, glm::vec3(1e5f, -3.0f, 2.0f), spread, rng);
    expectTreeHolds(set, set.build());
  }
}

TEST(EmitterTree, ConesOfOneNormalStayNarrowAndSplitsBalanced) {
  // Triangles all facing down, their normals equal within rounding: the cones must not open up (the union
  // of two nearly equal axes once took them for opposite ones), and the splits must not peel a few lights
  // off a wide, flat set (a per-child axis factor once did: depth 53 for 100k lights).
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f), h(1.5f, 3.0f), turn(0.0f, 6.2831853f);
  LightSet set;
  for (int i = 0; i < 4096; ++i) {
    const glm::vec3 p(u(rng), h(rng), u(rng));
    const float t = turn(rng), s = 0.05f;
    const glm::vec3 a = p + s * glm::vec3(std::cos(t), 0, std::sin(t)), b = p + s * glm::vec3(std::cos(t + 2.0944f), 0, std::sin(t + 2.0944f)),
                    c = p + s * glm::vec3(std::cos(t + 4.1888f), 0, std::sin(t + 4.1888f));
    set.addTriangle(a, b, c, 1.0f, false);
  }
  const EmitterTree tree = set.build();
  expectTreeHolds(set, tree);
  EXPECT_GT(tree.nodes[0].cosNormalSpread, 0.9999f);
  EXPECT_LE(tree.depth, 2u * 12u);
  const DirectionCone one = DirectionCone::around(glm::vec3(0, -1, 0));
  const DirectionCone almost = DirectionCone::around(glm::normalize(glm::vec3(1e-7f, -1, 0)));
  EXPECT_LT(unite(one, almost).angle, 1e-3f);
  EXPECT_FLOAT_EQ(unite(one, DirectionCone::around(glm::vec3(0, 1, 0))).angle, kPi);
}

TEST(EmitterTree, StaysWithinItsTrailsOnDegenerateSets) {
  LightSet line;  // points ever farther apart: binned splits peel one off at a time
  for (int i = 0; i < 300; ++i) line.addPunctual(gpu::LIGHT_POINT, {std::pow(1.1f, float(i)), 0, 0}, {0, 0, -1}, 0, 1);
  const EmitterTree lineTree = line.build();
  expectTreeHolds(line, lineTree);
  EXPECT_LE(lineTree.depth, 40u + 9u + 1u);
  LightSet same;  // 2^16 lights at one point: medians, log2 levels
  for (int i = 0; i < 65536; ++i) same.addPunctual(gpu::LIGHT_POINT, {1, 2, 3}, {0, 0, -1}, 0, 1);
  EXPECT_LE(same.build().depth, 17u);
}

TEST(EmitterTree, BrightestShareCountsTheTopPercentOfFiniteLights) {
  std::vector<float> power(198, 1.0f);
  power.insert(power.begin() + 50, 100.0f);
  power.push_back(100.0f);
  power.push_back(0.0f);  // no power: not a light
  EXPECT_NEAR(brightestShareOf(power), 200.0 / 398.0, 1e-5);
  EXPECT_EQ(brightestShareOf({}), 0.0f);
  // A scene: 200 dim emissive quads (400 triangles) and one bright point light; the directional light
  // does not count. The brightest 1 %: the point light and 3 triangles.
  GltfBuilder b;
  const int dim = b.addMaterial(lambertMaterial({0, 0, 0}, {0.1f, 0.1f, 0.1f}));
  for (int i = 0; i < 200; ++i)
    b.addMesh({{float(i), 0, 0}, {float(i) + 0.5f, 0, 0}, {float(i) + 0.5f, 0, 0.5f}, {float(i), 0, 0.5f}}, {0, 2, 1, 0, 3, 2}, dim);
  b.addPointLight({0, 2, 0}, {1, 1, 1}, 1000.0f);
  b.addLight({{"type", "directional"}, {"intensity", 1e6}}, {0, 5, 0}, kLookDown);
  const Scene scene = loadGltf(b.write(tempDir("emitter_tree") + "/share.gltf"));
  const double triangle = kPi * 0.1 * 0.125, point = 4 * kPi * 1000.0;
  EXPECT_NEAR(brightestLightsShare(scene), (point + 3 * triangle) / (point + 400 * triangle), 1e-4);
  EXPECT_NEAR(analyseScene(scene).brightestLightsShare, brightestLightsShare(scene), 1e-7);
}

TEST(EmitterTree, NoTreeWithoutFiniteLights) {
  LightSet set;
  set.addPunctual(gpu::LIGHT_DIRECTIONAL, {}, {0, -1, 0}, 0.0f, 1.0f);
  const EmitterTree tree = set.build();
  EXPECT_TRUE(tree.nodes.empty());
  EXPECT_EQ(tree.trails.size(), 1u);
}

// A floor, a glossy metal block and a coloured wall under 64 small emissive quads of three colours (some
// double-sided, some facing away), a point light near the wall's corner, a spot light and a directional
// light: every kind the tree holds, and one it does not.
nlohmann::json mixedLightsScene() {
  GltfBuilder b;
  const int floor = b.addMaterial(lambertMaterial({0.7f, 0.7f, 0.7f}));
  const int wall = b.addMaterial(lambertMaterial({0.8f, 0.3f, 0.2f}));
  nlohmann::json metal = lambertMaterial({0.9f, 0.8f, 0.6f});
  metal["pbrMetallicRoughness"]["metallicFactor"] = 1.0;
  metal["pbrMetallicRoughness"]["roughnessFactor"] = 0.2;
  b.addMesh({{-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}}, {0, 1, 2, 0, 2, 3}, floor);
  b.addMesh({{-3, 0, -2}, {3, 0, -2}, {3, 3, -2}, {-3, 3, -2}}, {0, 1, 2, 0, 2, 3}, wall);
  b.addBox({0.3f, 0, -1}, {1.2f, 0.6f, 0}, b.addMaterial(metal));
  const glm::vec3 colours[3] = {{4, 1, 0.5f}, {0.5f, 3, 1}, {1, 0.5f, 5}};
  int emitters[3][2];
  for (int c = 0; c < 3; ++c)
    for (int sided = 0; sided < 2; ++sided) emitters[c][sided] = b.addMaterial(lambertMaterial({0, 0, 0}, colours[c], sided == 1));
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      const float x = -2.0f + 0.5f * float(i), z = -1.8f + 0.45f * float(j), y = 1.5f + 0.1f * float((i * 3 + j) % 4);
      const float s = 0.08f;
      const bool down = (i + j) % 5 != 0;  // the others face up, lighting the floor only if double-sided
      std::vector<glm::vec3> quad = {{x, y, z}, {x + s, y, z}, {x + s, y, z + s}, {x, y, z + s}};
      std::vector<uint32_t> indices = down ? std::vector<uint32_t>{0, 1, 2, 0, 2, 3} : std::vector<uint32_t>{0, 2, 1, 0, 3, 2};
      b.addMesh(quad, indices, emitters[(i + 2 * j) % 3][(i * j) % 3 == 0]);
    }
  b.addPointLight({-2.8f, 0.2f, -1.8f}, {1, 0.9f, 0.8f}, 0.5f);
  b.addLight({{"type", "spot"}, {"color", {0.6, 0.8, 1.0}}, {"intensity", 6.0}, {"spot", {{"outerConeAngle", 0.5}, {"innerConeAngle", 0.3}}}},
             {1.5f, 2.5f, 1.0f}, kLookDown);
  b.addLight({{"type", "directional"}, {"intensity", 0.3}}, {0, 5, 0}, turnMinusZTo(glm::normalize(glm::vec3(0.3f, -1.0f, -0.2f))));
  b.setCamera({0, 1.2f, 3.5f}, 0.9f);
  return b.document();
}

std::vector<Image> tileMeansOverSeeds(GpuScene& scene, const std::string& sampler, uint32_t size, uint32_t spp,
                                      uint32_t seeds, uint32_t tile) {
  std::vector<Image> means;
  for (uint32_t seed = 1; seed <= seeds; ++seed) {
    const MethodRun run = runArgs(scene, "--method pt --light-sampler " + sampler + " --spp " + std::to_string(spp) +
                                             " --seed " + std::to_string(seed), size, size);
    expectCleanRender(run.output);
    means.push_back(tileMeans(run.output.image, tile));
  }
  return means;
}

// 8 x 8 tiles x 3 channels: Bonferroni at a family-wise 1 % two-sided wants |t| < 3.9 for normal
// means; Welch's t of 16 + 16 renders has heavier tails: 4.6 at 30 degrees of freedom. A walk whose
// probability is 10 % off (the tree's light choices weighted 0.9) gives t 6.1 here.
TEST(EmitterTreeRender, MeansMatchThePowerSamplerAtEveryScaleAndPlace) {
  const nlohmann::json doc = mixedLightsScene();
  const std::pair<const char*, nlohmann::json> variants[] = {
      {"at the origin", doc}, {"1e5 away at scale 1e-3", transformed(doc, glm::vec3(1e5f, -2e5f, 5e4f), 1e-3)}};
  for (const auto& [name, document] : variants) {
    SCOPED_TRACE(name);
    GpuScene scene = uploadScene(context(), loadGltf(GltfBuilder::write(document, tempDir("emitter_tree") + "/mixed.gltf")));
    ASSERT_GT(scene.summary.emitterTreeDepth, 6u);
    const std::vector<Image> tree = tileMeansOverSeeds(scene, "tree", 32, 64, 16, 4);
    const std::vector<Image> power = tileMeansOverSeeds(scene, "power", 32, 64, 16, 4);
    const WorstT worst = worstTileT(tree, power);
    RecordProperty(std::string("worst_t ") + name, std::to_string(worst.t));
    EXPECT_LT(worst.t, 4.6) << worst;
  }
}

// 1024 emissive quads over a 16 m floor seen from above: the power sampler draws a light anywhere on it,
// the tree one near the point. At equal samples the noise between two seeds' renders must fall by half.
TEST(EmitterTreeRender, LowersNoiseWhereEmittersAreMany) {
  GltfBuilder b;
  const int floor = b.addMaterial(lambertMaterial({0.6f, 0.6f, 0.6f}));
  b.addMesh({{-8, 0, -8}, {-8, 0, 8}, {8, 0, 8}, {8, 0, -8}}, {0, 1, 2, 0, 2, 3}, floor);
  const int glow = b.addMaterial(lambertMaterial({0, 0, 0}, {2, 1.5f, 1}));
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  for (int i = 0; i < 32; ++i)
    for (int j = 0; j < 32; ++j) {
      const float x = -8.0f + 0.5f * float(i), z = -8.0f + 0.5f * float(j), y = 2.0f, s = 0.1f;
      const uint32_t base = uint32_t(positions.size());
      for (glm::vec3 p : {glm::vec3(x, y, z), glm::vec3(x + s, y, z), glm::vec3(x + s, y, z + s), glm::vec3(x, y, z + s)}) positions.push_back(p);
      for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) indices.push_back(base + k);
    }
  b.addMesh(positions, indices, glow);
  // Below the emitters, 30 degrees down: the camera sees none of them, only the floor they light.
  b.setCamera({0, 1.5f, 2.0f}, 0.8f, glm::vec4(-0.38268343f, 0, 0, 0.92387953f));
  GpuScene scene = uploadScene(context(), loadGltf(b.write(tempDir("emitter_tree") + "/floor.gltf")));
  auto noise = [&](const std::string& sampler) {
    std::vector<Image> images;
    for (uint32_t seed : {1u, 2u})
      images.push_back(runArgs(scene, "--method pt --max-depth 2 --light-sampler " + sampler + " --spp 4 --seed " +
                                          std::to_string(seed), 48, 48).output.image);
    return rmse(images[0], images[1]);
  };
  const double tree = noise("tree"), power = noise("power");
  RecordProperty("rmse_ratio", std::to_string(tree / power));
  EXPECT_LT(tree, 0.5 * power) << "tree " << tree << " power " << power;
}

TEST(EmitterTreeRender, AutoTakesTheTreeWhereEmittersAreManyAndNoneDominates) {
  GpuScene cornell = uploadScene(context(), loadGltf(kCornell));
  RenderSettings settings;
  settings.method = Method::PathTracer;
  EXPECT_FALSE(planPathTracer(settings.frame, settings.pathTracer, cornell.features, std::nullopt).lightTree);
  SceneFeatures many = cornell.features;
  many.emissiveTriangles = kLightTreeMinLights;
  many.brightestLightsShare = 0.1f;
  EXPECT_TRUE(planPathTracer(settings.frame, settings.pathTracer, many, std::nullopt).lightTree);
  SceneFeatures fewCarryMost = many;  // a ceiling light over a glowing floor: power sampling finds it
  fewCarryMost.brightestLightsShare = 0.8f;
  const PathTracerPlan powerPlan = planPathTracer(settings.frame, settings.pathTracer, fewCarryMost, std::nullopt);
  EXPECT_FALSE(powerPlan.lightTree);
  EXPECT_NE(describePlan(powerPlan).find("80 % of their power"), std::string::npos) << describePlan(powerPlan);
  settings.pathTracer.lightSampler = LightSampler::Power;
  EXPECT_FALSE(planPathTracer(settings.frame, settings.pathTracer, many, std::nullopt).lightTree);
  settings.pathTracer.lightSampler = LightSampler::Tree;
  EXPECT_TRUE(planPathTracer(settings.frame, settings.pathTracer, cornell.features, std::nullopt).lightTree);
  EXPECT_NE(describePlan(planPathTracer(settings.frame, settings.pathTracer, many, std::nullopt)).find("light tree"), std::string::npos);
}

}  // namespace
}  // namespace manylight::test
