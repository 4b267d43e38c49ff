// The many-light stages on their own (src/render/many_light): a resident light set over several chunks, and
// the gather of a selection given as ranges, as a list, and as a list of weighted entries.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "render/many_light/gather.h"
#include "scene/gltf_loader.h"
#include "render/many_light/light_set.h"
#include "render/many_light/nearest_lights.h"
#include "render/many_light/primary_hits.h"
#include "scene_builder.h"
#include "test_support.h"
#include "render/many_light/visibility.h"

namespace manylight::test {
namespace {

class Stages : public GpuTest {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    scene_ = uploadScene(context(), loadGltf(kCornell));
    setImageSize(context(), scene_, kSize, kSize);
  }
  void TearDown() override {
    destroyGpuScene(context(), scene_);
    GpuTest::TearDown();
  }

  static constexpr uint32_t kSize = 16, kPixels = kSize * kSize;
  GpuScene scene_;
  PassRunner runner_{context()};
  CounterBuffer counters_{context(), runner_};
  StageContext stage_{context(), pipelines(), scene_, runner_, counters_};
};

// Every light of a resident set of several chunks, gathered through shadow maps into the pixels of one set
// of primary hits three ways: each chunk as a range; one list naming every light once (weight 1); a list
// naming every light twice, in the opposite order the second time, with weights 0.25 and 0.75. And the
// same light paths as a streamed set, each chunk gathered as it is complete, through one chunk's storage.
// All four are the same sum (up to float rounding): a light fetched from the wrong chunk or slot, a map
// of the wrong entry or a weight not applied would change it.
TEST_F(Stages, AGatherOfWeightedListsSumsWhatTheRangesSum) {
  PrimaryHits primary(stage_, kSize, kSize, 1);
  Buffer direct = createBuffer(context(), sizeof(glm::vec4) * kPixels, "direct light");
  clearBuffer(context(), direct);
  primary.trace(0, 7, {7, 0}, 1, direct.address);

  const uint32_t chunkCapacity = 64;
  LightSet lights(stage_, LightSetConfig{300, 7, chunkCapacity, LightResidency::Resident});
  lights.generate([](const LightChunk&) {});  // resident: nothing to do until every light exists
  ASSERT_GE(lights.chunks().size(), 4u);
  uint64_t inChunks = 0;
  for (size_t c = 0; c < lights.chunks().size(); ++c) {
    const LightChunk& chunk = lights.chunks()[c];
    EXPECT_EQ(chunk.firstLight, c * chunkCapacity);
    if (c + 1 < lights.chunks().size()) {
      EXPECT_GT(chunk.count + LightSet::kMaxVplBounces, chunkCapacity);
    }
    inChunks += chunk.count;
  }
  EXPECT_EQ(inChunks, lights.lightCount());
  EXPECT_GE(lights.lightCount(), 300u);

  ShadowMaps maps(stage_, 16);
  LightGather gather(stage_, GatherConfig{VplVisibility::ShadowMap, {}, INFINITY});
  Buffer indirect = createBuffer(context(), sizeof(glm::vec4) * kPixels, "VPL light");
  Buffer removed = createBuffer(context(), sizeof(glm::vec4) * kPixels, "clamped-away light");
  auto gatherSelection = [&](const gpu::LightSelection& selection) {
    forEachSelectionPart(selection, ShadowMaps::kBatch, [&](const gpu::LightSelection& part) {
      maps.render(part);
      gather.gather("gather_vpls", part, &maps,
                    GatherTarget{primary.hits(0), kPixels, false, indirect.address, removed.address});
    });
  };
  auto gatherAll = [&](const std::vector<gpu::LightSelection>& selections) {
    clearBuffer(context(), indirect);
    clearBuffer(context(), removed);
    for (const gpu::LightSelection& selection : selections) gatherSelection(selection);
    runner_.flush();
    return downloadAll<glm::vec4>(context(), indirect, kPixels);
  };

  std::vector<gpu::LightSelection> ranges;
  std::vector<gpu::LightEntry> once, twice;
  for (const LightChunk& chunk : lights.chunks()) {
    ranges.push_back(lights.all(chunk));
    for (uint32_t i = 0; i < chunk.count; ++i) {
      once.push_back({chunk.firstLight + i, 1.0f});
      twice.push_back({chunk.firstLight + i, 0.25f});
    }
  }
  for (auto it = once.rbegin(); it != once.rend(); ++it) twice.push_back({it->light, 0.75f});
  Buffer onceList = createBufferWith<gpu::LightEntry>(context(), once, "light list");
  Buffer twiceList = createBufferWith<gpu::LightEntry>(context(), twice, "weighted light list");

  std::vector<glm::vec4> byRanges = gatherAll(ranges);
  std::vector<glm::vec4> byList = gatherAll({lights.list(onceList.address, uint32_t(once.size()))});
  std::vector<glm::vec4> byWeights = gatherAll({lights.list(twiceList.address, uint32_t(twice.size()))});
  clearBuffer(context(), indirect);
  clearBuffer(context(), removed);
  LightSet streamed(stage_, LightSetConfig{300, 7, chunkCapacity, LightResidency::Streamed});
  streamed.generate([&](const LightChunk& chunk) { gatherSelection(streamed.all(chunk)); });
  runner_.flush();
  std::vector<glm::vec4> byStreaming = downloadAll<glm::vec4>(context(), indirect, kPixels);
  ASSERT_EQ(streamed.lightCount(), lights.lightCount());
  ASSERT_GT(sumRgb(byRanges), 0.0);
  int lit = 0;
  for (uint32_t i = 0; i < kPixels; ++i)
    for (int c = 0; c < 3; ++c) {
      const float expected = byRanges[i][c];
      lit += expected > 0;
      ASSERT_NEAR(byList[i][c], expected, 1e-5f * expected + 1e-9f) << "pixel " << i << " channel " << c;
      ASSERT_NEAR(byWeights[i][c], expected, 1e-5f * expected + 1e-9f) << "pixel " << i << " channel " << c;
      ASSERT_NEAR(byStreaming[i][c], expected, 1e-5f * expected + 1e-9f) << "pixel " << i << " channel " << c;
    }
  EXPECT_GT(lit, int(kPixels));  // most pixels see some VPL light, in every channel of the white walls
}

// A room of 5120 triangles (an inward icosphere) lit by a point light, with a camera inside: a tile of a
// 32² map sees about 5120 / 32 of them, more than a tile's list holds (render_shadow_maps.comp:
// SHADOW_TILE_LIST, 64), so its texels go through the BVH one by one.
std::string denseRoom(const std::string& dir) {
  GltfBuilder b;
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  icosphere(4, 2.0f, true, positions, indices);
  b.addMesh(positions, indices, b.addMaterial(lambertMaterial({0.7f, 0.6f, 0.5f})));
  b.addPointLight({0.4f, 0.9f, -0.3f}, {1, 1, 1}, 10.0f);
  b.setCamera({0, 0, 1.0f}, 1.0f);
  return b.write(dir + "/dense-room.gltf");
}

class ShadowMapTiles : public GpuTest {
 protected:
  // Maps of `size`² for the first lights of a light set and for the primary hits of the first pixels,
  // rendered from tile lists and by a ray per texel: texel for texel the same depth.
  void expectTheMapsOfARayPerTexel(const std::string& path, uint32_t size) {
    SCOPED_TRACE(path + ", maps of " + std::to_string(size) + "²");
    GpuScene scene = uploadScene(context(), loadGltf(path));
    setImageSize(context(), scene, kImage, kImage);
    PassRunner runner(context());
    CounterBuffer counters(context(), runner);
    StageContext stage{context(), pipelines(), scene, runner, counters};
    LightSet lights(stage, LightSetConfig{kMaps, 11, 512, LightResidency::Resident});
    lights.generate([](const LightChunk&) {});
    gpu::LightSelection selection = lights.all(lights.chunks()[0]);
    selection.entryCount = std::min(selection.entryCount, kMaps);
    ASSERT_GT(selection.entryCount, 100u);

    PrimaryHits primary(stage, kImage, kImage, 1);
    Buffer direct = createBuffer(context(), sizeof(glm::vec4) * kImage * kImage, "direct light");
    clearBuffer(context(), direct);
    primary.trace(0, 3, {3, 0}, 1, direct.address);
    std::vector<uint32_t> pixels(kImage * kImage);
    for (uint32_t i = 0; i < pixels.size(); ++i) pixels[i] = i;
    Buffer pointIndices = createBufferWith<uint32_t>(context(), pixels, "receiver pixels");

    auto render = [&](ShadowMapRays rays, bool atPoints) {
      ShadowMaps maps(stage, size, rays);
      if (atPoints)
        maps.renderAtPoints(primary.hits(0), pointIndices.address, 0, kImage * kImage);
      else
        maps.render(selection);
      runner.flush();
      return downloadAll<float>(context(), maps.depthBuffer(), size_t(ShadowMaps::kBatch) * size * size);
    };
    for (bool atPoints : {false, true}) {
      const uint32_t count = atPoints ? kImage * kImage : selection.entryCount;
      std::vector<float> listed = render(ShadowMapRays::TileLists, atPoints);
      std::vector<float> traversed = render(ShadowMapRays::EveryTexelTraversed, atPoints);
      size_t differing = 0, occluded = 0;
      const size_t texels = size_t(count) * size * size;
      for (size_t i = 0; i < texels; ++i) {
        occluded += traversed[i] > 0.0f && traversed[i] < 1e38f;
        differing += !(std::abs(listed[i] - traversed[i]) <= 1e-6f * traversed[i]);
      }
      EXPECT_GT(occluded, texels / 2) << (atPoints ? "points" : "lights");  // closed rooms: most texels hit
      EXPECT_EQ(differing, 0u) << (atPoints ? "points" : "lights") << ": of " << texels << " texels";
    }
    destroyGpuScene(context(), scene);
  }
  static constexpr uint32_t kImage = 16, kMaps = 200;
};

// The maps the renderer makes from tile lists are those of one BVH ray per texel, texel for texel: in
// the Cornell box, in the glossy corner-light room (its lights crowd a corner), in the Cornell box 1e4
// from the origin at a thousandth of its size, and in a room whose tiles overflow their lists; at map
// sizes of one tile whose cone is too wide to cull (4), of partial tiles (12), one round of tiles (32)
// and four rounds (64); for lights' maps and for receiver points' (row-column sampling's rows).
TEST_F(ShadowMapTiles, TileListsGiveTheMapsOfARayPerTexel) {
  const std::string dir = tempDir("shadow-map-tiles");
  const std::string far = GltfBuilder::write(transformed(readJson(kCornell), {1e4f, -2e4f, 5e3f}, 1e-3), dir + "/far.gltf");
  for (uint32_t size : {4u, 12u, 32u, 64u}) expectTheMapsOfARayPerTexel(kCornell, size);
  for (const std::string& path : {kCornerLight, far, denseRoom(dir)}) expectTheMapsOfARayPerTexel(path, 32);
}

std::vector<float> bruteForceKthNearest(const std::vector<glm::vec3>& points, uint32_t k) {
  std::vector<float> out(points.size(), 0.0f);
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<float> d;
    for (size_t j = 0; j < points.size(); ++j)
      if (j != i) d.push_back(glm::length(points[j] - points[i]));
    std::sort(d.begin(), d.end());
    if (!d.empty()) out[i] = d[std::min<size_t>(k, d.size()) - 1];
  }
  return out;
}

// Points like a light set's: on three walls of a room 1e4 from the origin, a dense cluster in a corner,
// duplicates, and one light far from the rest.
std::vector<glm::vec3> roomLikePoints(uint32_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const glm::vec3 offset(1e4f, -3e3f, 2e3f);
  std::vector<glm::vec3> points;
  for (uint32_t i = 0; i < n; ++i) {
    float a = u(rng) * 4, b = u(rng) * 3;
    switch (i % 4) {
      case 0: points.push_back(offset + glm::vec3(a, b, 0)); break;
      case 1: points.push_back(offset + glm::vec3(0, b, a)); break;
      case 2: points.push_back(offset + glm::vec3(a, 0, b)); break;
      default: points.push_back(offset + glm::vec3(u(rng), u(rng), u(rng)) * 0.01f); break;
    }
  }
  points.push_back(points[5]);
  points.push_back(points[5]);
  points.push_back(offset + glm::vec3(400, 300, 200));
  return points;
}

// The tree's k-th nearest distances are exactly the brute-force ones (no device).
TEST(NearestLights, KthNearestDistanceMatchesBruteForce) {
  std::vector<glm::vec3> points = roomLikePoints(3000, 7);
  for (uint32_t k : {1u, 5u, 20u}) {
    std::vector<float> grid = kthNearestDistance(points, k), exact = bruteForceKthNearest(points, k);
    for (size_t i = 0; i < points.size(); ++i) ASSERT_EQ(grid[i], exact[i]) << "point " << i << ", k " << k;
  }
  EXPECT_EQ(kthNearestDistance(points, 1)[5], 0.0f);  // coincident with its duplicates
}

TEST(NearestLights, FewPointsAndDegenerateSets) {
  EXPECT_EQ(kthNearestDistance({}, 4).size(), 0u);
  EXPECT_EQ(kthNearestDistance({glm::vec3(1)}, 4), std::vector<float>{0.0f});
  std::vector<glm::vec3> two = {glm::vec3(0), glm::vec3(3, 4, 0)};
  EXPECT_EQ(kthNearestDistance(two, 4), std::vector<float>({5.0f, 5.0f}));  // fewer than k others
  std::vector<glm::vec3> same(100, glm::vec3(2, 2, 2));
  for (float d : kthNearestDistance(same, 8)) EXPECT_EQ(d, 0.0f);
  std::vector<glm::vec3> line;  // all on one line: a flat bounding box
  for (int i = 0; i < 500; ++i) line.push_back(glm::vec3(float(i), 0, 0));
  std::vector<float> d = kthNearestDistance(line, 2);
  EXPECT_EQ(d[0], 2.0f);
  EXPECT_EQ(d[250], 1.0f);
}

// How long a million lights take (recorded, not asserted: timing is for benchmarks).
TEST(NearestLights, AMillionLightsInOnePass) {
  std::vector<glm::vec3> points = roomLikePoints(1000000, 3);
  auto start = std::chrono::steady_clock::now();
  std::vector<float> d = kthNearestDistance(points, 10);
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("ms_for_1m_lights_k10", std::to_string(ms));
  ASSERT_EQ(d.size(), points.size());
  for (size_t i = 0; i < points.size(); i += 9973) ASSERT_TRUE(std::isfinite(d[i]) && d[i] >= 0.0f);
}

}  // namespace
}  // namespace manylight::test
