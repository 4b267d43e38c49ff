// Lightcuts and stochastic lightcuts (--method lightcuts, stochastic-lightcuts): the light tree against
// its lights (no device), and the cuts against instant radiosity's image of the same light set: exact
// where every cluster is refined; lightcuts within the per-pixel bound the render writes (the layer
// "cut_bound") at the default error; stochastic lightcuts unbiased, over the draws' seeds.
#include <cmath>
#include <random>
#include <set>

#include "render/image_compare.h"
#include "render/many_light/light_tree.h"
#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "test_support.h"

namespace manylight::test {
namespace {

glm::vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  return glm::normalize(glm::vec3(n(rng), n(rng), n(rng)) + glm::vec3(1e-6f));
}

TreeLight light(glm::vec3 position, glm::vec3 normal, float weight, uint32_t index, bool caustic = false) {
  TreeLight l;
  l.position = position;
  l.normal = normal;
  l.weight = weight;
  l.diffuseBound = glm::vec3(weight * 0.1f, weight * 0.2f, weight * 0.3f);
  l.specularBound = glm::vec3(weight * (index % 3 == 0 ? 1.0f : 0.0f));
  l.index = index;
  l.key = index * 7 + 3;  // distinct, as light records' are
  l.caustic = caustic;
  return l;
}

// Uniform in a box, in 8 tight clusters, all at one point, and along a line ever farther apart.
std::vector<TreeLight> randomLights(uint32_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-10.0f, 10.0f), w(0.1f, 2.0f);
  std::vector<TreeLight> lights;
  for (uint32_t i = 0; i < n; ++i) lights.push_back(light({u(rng), u(rng), u(rng)}, randomUnit(rng), w(rng), i, i % 5 == 0));
  return lights;
}
std::vector<TreeLight> clusteredLights(uint32_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-100.0f, 100.0f), jitter(-0.01f, 0.01f), w(0.1f, 2.0f);
  std::vector<glm::vec3> centres(8);
  for (glm::vec3& c : centres) c = {u(rng), u(rng), u(rng)};
  std::vector<TreeLight> lights;
  for (uint32_t i = 0; i < n; ++i)
    lights.push_back(light(centres[i % 8] + glm::vec3(jitter(rng), jitter(rng), jitter(rng)), randomUnit(rng), w(rng), i));
  return lights;
}
std::vector<TreeLight> coincidentLights(uint32_t n, std::mt19937& rng) {
  std::vector<TreeLight> lights;
  for (uint32_t i = 0; i < n; ++i) lights.push_back(light({1e4f, -3.0f, 7.0f}, randomUnit(rng), 1.0f + float(i % 3), i));
  return lights;
}
std::vector<TreeLight> geometricLine(uint32_t n) {
  std::vector<TreeLight> lights;
  for (uint32_t i = 0; i < n; ++i) lights.push_back(light({std::pow(1.05f, float(i)), 0.0f, 0.0f}, {0, 0, 1}, 1.0f, i));
  return lights;
}

struct Subtree {
  std::vector<uint32_t> lights;  // leaves' light indices
  glm::vec3 diffuse{0.0f}, specular{0.0f};
  double weight = 0;
};

// Checks node `n` against the lights of its leaves, which it returns.
Subtree checkNode(const LightTree& tree, uint32_t n, const std::vector<TreeLight>& byIndex) {
  const gpu::LightTreeNode& node = tree.nodes.at(n);
  Subtree s;
  if (node.left == gpu::LIGHT_TREE_LEAF) {
    const TreeLight& l = byIndex.at(node.right);
    EXPECT_EQ(node.representative, l.index);
    EXPECT_EQ(node.boundsMin, l.position);
    s.lights = {l.index};
    s.diffuse = l.diffuseBound;
    s.specular = l.specularBound;
    s.weight = l.weight;
  } else {
    Subtree a = checkNode(tree, node.left, byIndex), b = checkNode(tree, node.right, byIndex);
    s.lights = a.lights;
    s.lights.insert(s.lights.end(), b.lights.begin(), b.lights.end());
    s.diffuse = a.diffuse + b.diffuse;
    s.specular = a.specular + b.specular;
    s.weight = a.weight + b.weight;
  }
  const float tolerance = 1e-5f * (1.0f + s.weight);
  EXPECT_NEAR(node.weight, s.weight, tolerance);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(node.diffuseBound[c], s.diffuse[c], tolerance);
    EXPECT_NEAR(node.specularBound[c], s.specular[c], tolerance);
  }
  bool representativeInside = false;
  for (uint32_t i : s.lights) {
    const TreeLight& l = byIndex[i];
    representativeInside |= node.representative == i;
    for (int c = 0; c < 3; ++c) {
      EXPECT_LE(node.boundsMin[c], l.position[c]);
      EXPECT_GE(node.boundsMax[c], l.position[c]);
    }
    if (node.coneCos > -1.0f) EXPECT_GE(glm::dot(node.coneAxis, l.normal), node.coneCos - 1e-4f) << "light " << i;
  }
  EXPECT_TRUE(representativeInside) << "node " << n;
  return s;
}

// Every light of weight > 0 in exactly one leaf; every node's box, cone and sums hold its lights; its
// representative is one of them; the caustic lights apart where asked; no tree deeper than its bound.
TEST(LightTree, NodesBoundTheirLightsOnRandomClusteredCoincidentAndLineSets) {
  std::mt19937 rng(7);
  const std::vector<std::pair<const char*, std::vector<TreeLight>>> sets = {
      {"random", randomLights(3000, rng)},       {"clustered", clusteredLights(2000, rng)},
      {"coincident", coincidentLights(257, rng)}, {"line", geometricLine(600)},
      {"one", randomLights(1, rng)}};
  for (const auto& [name, lights] : sets)
    for (bool apart : {false, true}) {
      SCOPED_TRACE(std::string(name) + (apart ? ", caustics apart" : ""));
      std::vector<TreeLight> byIndex = lights;
      byIndex.push_back(light({0, 0, 0}, {0, 0, 1}, 0.0f, uint32_t(lights.size())));  // weightless: left out
      const LightTree tree = buildLightTree(byIndex, apart, 3);
      ASSERT_NE(tree.root, gpu::LIGHT_TREE_LEAF);
      EXPECT_EQ(tree.lightCount, lights.size());
      EXPECT_EQ(tree.nodes.size(), 2 * lights.size() - 1);  // the two trees' root joins them
      EXPECT_LE(tree.depth, 40 + uint32_t(std::ceil(std::log2(double(lights.size())))) + 2);
      const Subtree all = checkNode(tree, tree.root, byIndex);
      EXPECT_EQ(all.lights.size(), lights.size());
      EXPECT_EQ(std::set<uint32_t>(all.lights.begin(), all.lights.end()).size(), lights.size());
      size_t others = 0;
      for (const TreeLight& l : lights) others += !l.caustic;
      if (!apart || others == lights.size()) {
        EXPECT_EQ(tree.rootWithoutCaustics, tree.root);
      } else if (others == 0) {
        EXPECT_EQ(tree.rootWithoutCaustics, gpu::LIGHT_TREE_LEAF);
      } else {
        const Subtree without = checkNode(tree, tree.rootWithoutCaustics, byIndex);
        EXPECT_EQ(without.lights.size(), others);
        for (uint32_t i : without.lights) EXPECT_FALSE(byIndex[i].caustic);
      }
    }
}

// The root's representative is light i with probability weight_i / weight, over the draws' seeds.
TEST(LightTree, RepresentativesAreDrawnInProportionToWeight) {
  std::vector<TreeLight> lights;
  for (uint32_t i = 0; i < 4; ++i) lights.push_back(light({float(i), 0, 0}, {0, 0, 1}, float(i + 1), i));
  std::vector<int> chosen(4, 0);
  const int draws = 20000;
  for (int seed = 0; seed < draws; ++seed) chosen[buildLightTree(lights, false, seed).nodes[0].representative]++;
  for (uint32_t i = 0; i < 4; ++i) {
    const double p = (i + 1) / 10.0, sigma = std::sqrt(p * (1 - p) / draws);
    EXPECT_NEAR(chosen[i] / double(draws), p, 4.5 * sigma) << "light " << i;
  }
}

RenderSettings lightcutSettings(uint32_t lights, Method method = Method::Lightcuts) {
  RenderSettings s = presetSettings(method);
  s.manyLight.lights.count = lights;
  s.manyLight.direct.samples = 4;
  return s;
}

class Lightcuts : public GpuTest {};

// With no error allowed and room for every light, each cut refines to the leaves: the image is the
// brute-force image of the same light set, in every channel (to float summation order). The Cornell
// box's walls are coloured; the anisotropic tableau's glossy and metal surfaces have specular bounds
// and caustic casters (their lights start cuts of their own).
TEST_F(Lightcuts, EveryClusterRefinedIsTheBruteForceImage) {
  for (const std::string& path : {kCornell, scenePath("anisotropic-tableau.gltf")}) {
    SCOPED_TRACE(path);
    GpuScene scene = uploadScene(context(), loadGltf(path));
    RenderSettings s = lightcutSettings(384);
    s.manyLight.lightcuts.cutError = 0.0f;
    s.manyLight.lightcuts.maxCut = 1024;
    RenderOutput brute = renderSettings(scene, everyLight(s), 24, 24);
    RenderOutput cuts = renderSettings(scene, s, 24, 24);
    expectCleanRender(cuts);
    EXPECT_LE(cuts.methodStats["lightcuts"]["tree_lights"].get<uint64_t>(), brute.methodStats["vpl_count"].get<uint64_t>());
    EXPECT_EQ(cuts.methodStats["lightcuts"]["cuts_at_max_fraction"].get<double>(), 0.0);
    const ImageDifference c = compareImages(cuts.image, brute.image);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(c.meanRatio[ch], 1.0, 1e-5) << "channel " << ch;
    EXPECT_LT(c.relMse, 1e-10);
    destroyGpuScene(context(), scene);
  }
}

// At the default 2 %, each pixel's light lies within the bound the render writes of every light's, in
// every channel, on the coloured Cornell box and the glossy tableau; and the image is close to it.
TEST_F(Lightcuts, PixelsLieWithinTheirBoundAndNearBruteForce) {
  for (const std::string& name : {"cornell-box.gltf", "anisotropic-tableau.gltf"}) {
    SCOPED_TRACE(name);
    GpuScene scene = uploadScene(context(), loadGltf(scenePath(name)));
    RenderSettings s = lightcutSettings(2048);
    RenderOutput brute = renderSettings(scene, everyLight(s), 32, 32);
    RenderOutput cuts = renderSettings(scene, s, 32, 32);
    expectCleanRender(cuts);
    ASSERT_EQ(cuts.layers.count("cut_bound"), 1u);
    const Image& bound = cuts.layers.at("cut_bound");
    uint32_t outside = 0;
    double boundSum = 0, errorSum = 0;
    for (size_t i = 0; i < bound.pixels.size(); ++i)
      for (int ch = 0; ch < 3; ++ch) {
        const double error = std::abs(cuts.image.pixels[i][ch] - brute.image.pixels[i][ch]);
        const double b = bound.pixels[i][ch];
        outside += error > b * (1 + 1e-4) + 1e-6 * std::abs(brute.image.pixels[i][ch]) + 1e-7;
        boundSum += b, errorSum += error;
      }
    EXPECT_EQ(outside, 0u);
    EXPECT_GT(boundSum, errorSum);  // a bound that is not the error itself
    const ImageDifference c = compareImages(cuts.image, brute.image);
    EXPECT_LT(c.relMse, 2e-3);
    const double meanCut = cuts.methodStats["lightcuts"]["mean_cut"].get<double>();
    EXPECT_GT(meanCut, 1.0);
    EXPECT_LT(meanCut, 0.5 * cuts.methodStats["lightcuts"]["tree_lights"].get<double>());  // far fewer than every light
    RecordProperty(std::string("relmse_") + name, std::to_string(c.relMse));
    destroyGpuScene(context(), scene);
  }
}

// A stochastic cut as large as the light set is every light, each drawn with probability 1: the
// brute-force image, in every channel.
TEST_F(Lightcuts, AStochasticCutOfEveryLightIsTheBruteForceImage) {
  GpuScene scene = uploadScene(context(), loadGltf(scenePath("anisotropic-tableau.gltf")));
  RenderSettings s = lightcutSettings(256, Method::StochasticLightcuts);
  s.manyLight.stochasticCuts.cutSize = 1024;
  RenderOutput brute = renderSettings(scene, everyLight(s), 24, 24);
  RenderOutput cuts = renderSettings(scene, s, 24, 24);
  expectCleanRender(cuts);
  EXPECT_EQ(cuts.layers.count("cut_bound"), 0u);  // no bound: an estimate
  const ImageDifference c = compareImages(cuts.image, brute.image);
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(c.meanRatio[ch], 1.0, 1e-5) << "channel " << ch;
  EXPECT_LT(c.relMse, 1e-10);
  destroyGpuScene(context(), scene);
}

// Unbiased with respect to instant radiosity's image of the same light set: over independent draws
// (--cut-seed; the same lights and primary hits), the mean stochastic-lightcuts image matches the
// brute-force one in every channel of every 4x4 tile, by a t-test on each with a Bonferroni bound on
// the family (108 tests a scene, family-wise significance 1 %), on the coloured Cornell box and the
// glossy tableau, with cuts of 8 clusters over 1024 lights (most clusters hold many lights).
TEST_F(Lightcuts, StochasticCutsAreUnbiasedOverTheirDraws) {
  const uint32_t size = 24, tiles = 6, trials = 24;
  for (const std::string& name : {"cornell-box.gltf", "anisotropic-tableau.gltf"}) {
    SCOPED_TRACE(name);
    GpuScene scene = uploadScene(context(), loadGltf(scenePath(name)));
    RenderSettings s = lightcutSettings(1024, Method::StochasticLightcuts);
    s.manyLight.stochasticCuts.cutSize = 8;
    RenderOutput brute = renderSettings(scene, everyLight(s), size, size);
    std::vector<Image> means;
    for (uint32_t t = 0; t < trials; ++t) {
      s.manyLight.lightTree.choiceSeed = 100 + t;
      RenderOutput out = renderSettings(scene, s, size, size);
      expectCleanRender(out);
      ASSERT_EQ(out.methodStats["stochastic_lightcuts"]["cut_size"], 8u);
      means.push_back(tileMeans(out.image, size / tiles));
    }
    const double tCritical = 4.9;  // two-sided 0.01 / 108 with 23 degrees of freedom
    const WorstT worst = worstTileT(means, tileMeans(brute.image, size / tiles));
    EXPECT_LT(worst.t, tCritical) << worst;
    RecordProperty(std::string("worst_t_") + name, std::to_string(worst.t));
    destroyGpuScene(context(), scene);
  }
}

// What lightcuts cannot bound is refused, naming the option.
TEST(LightcutsPlan, WhatItCannotBoundIsAUsageError) {
  const SceneFeatures features = analyseScene(loadGltf(kCornell));
  auto refusal = [&](const std::string& args) {
    return usageErrorOf([&] { planMethod(parseRenderSettings(args), features); });
  };
  EXPECT_NE(refusal("--method lightcuts --light-model vsl").find("--light-model vsl"), std::string::npos);
  EXPECT_NE(refusal("--method lightcuts --compensate").find("--compensate"), std::string::npos);
  EXPECT_NE(refusal("--method lightcuts --visibility shadow-map").find("--visibility ray"), std::string::npos);
  EXPECT_EQ(refusal("--method lightcuts --cut-error 0.05 --max-cut 64"), "");
  EXPECT_TRUE(planMethod(parseRenderSettings("--method lightcuts --cut-error 0.05"), features).unused.empty());
  EXPECT_THROW(parseRenderSettings("--method lightcuts --cut-error 2"), UsageError);
  EXPECT_THROW(parseRenderSettings("--method lightcuts --max-cut 0"), UsageError);
  EXPECT_NE(refusal("--method stochastic-lightcuts --light-model vsl").find("stochastic-lightcuts"), std::string::npos);
  EXPECT_FALSE(planMethod(parseRenderSettings("--method stochastic-lightcuts --cut-error 0.1"), features).unused.empty());
  EXPECT_TRUE(planMethod(parseRenderSettings("--method stochastic-lightcuts --cut-size 16 --cut-seed 3"), features).unused.empty());
}

}  // namespace
}  // namespace manylight::test
