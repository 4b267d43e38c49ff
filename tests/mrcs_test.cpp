// Matrix row-column sampling (--method mrcs): the clustering on synthetic reduced matrices (no device),
// and the renders against instant radiosity's image of the same light set.
#include <cmath>
#include <random>
#include <set>

#include "render/many_light/clustering.h"
#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "render/image_compare.h"
#include "shaders/many_light/mrcs_types.h"
#include "render/many_light/row_column.h"
#include "test_support.h"

namespace manylight::test {
namespace {

// Three groups of 100 lit columns, each group's directions near one axis of the projection, norms from
// 0.5 to 2, and 20 lights no row saw.
ReducedColumns threeGroupsAndUnseen() {
  ReducedColumns columns;
  columns.dims = 8;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> jitter(-0.05f, 0.05f), norm(0.5f, 2.0f), place(0.0f, 10.0f);
  for (uint32_t j = 0; j < 320; ++j) {
    const bool unseen = j >= 300;
    columns.norm.push_back(unseen ? 0.0f : norm(rng));
    std::vector<float> u(8, 0.0f);
    if (!unseen) {
      for (float& x : u) x = jitter(rng);
      u[j / 100] += 1.0f;
    }
    columns.direction.insert(columns.direction.end(), u.begin(), u.end());
    columns.position.push_back({place(rng), place(rng), place(rng)});
  }
  return columns;
}

int groupOf(uint32_t j) { return j >= 300 ? 3 : int(j / 100); }

TEST(RowColumnClustering, RecoversKnownGroupsAndKeepsEveryLightOnce) {
  ReducedColumns columns = threeGroupsAndUnseen();
  for (uint64_t seed : {1u, 2u, 3u}) {
    Clustering c = clusterLights(columns, 12, seed);
    EXPECT_EQ(c.zeroColumns, 20u);
    EXPECT_LE(c.clusters.size(), 12u);
    std::multiset<uint32_t> seen;
    uint32_t unseenClusters = 0;
    for (const LightCluster& cluster : c.clusters) {
      ASSERT_FALSE(cluster.members.empty());
      std::set<int> groups;
      for (uint32_t j : cluster.members) groups.insert(groupOf(j)), seen.insert(j);
      EXPECT_EQ(groups.size(), 1u) << "a cluster mixes groups (seed " << seed << ")";
      EXPECT_EQ(cluster.byNorm, *groups.begin() != 3);
      unseenClusters += !cluster.byNorm;
    }
    EXPECT_EQ(unseenClusters, 3u);  // a quarter of 12
    EXPECT_EQ(seen.size(), columns.size());
    EXPECT_EQ(std::set<uint32_t>(seen.begin(), seen.end()).size(), columns.size());
    // Far below one cluster per group of mixed directions: what splitting by the cost formula buys.
    std::vector<uint32_t> all(300);
    for (uint32_t j = 0; j < 300; ++j) all[j] = j;
    EXPECT_LT(c.cost, 0.05 * clusterCost(columns, all));
  }
}

// E[sum of weight x value] over the representatives is the sum of every light's value, for values
// unlike the norms (the lights the rows barely saw included): the estimate is unbiased.
TEST(RowColumnClustering, RepresentativesAreUnbiasedForAnyColumnValues) {
  ReducedColumns columns = threeGroupsAndUnseen();
  std::vector<uint32_t> lightIndex(columns.size());
  std::vector<double> value(columns.size());
  double exact = 0;
  for (uint32_t j = 0; j < columns.size(); ++j) {
    lightIndex[j] = 1000 + j;
    value[j] = 1.0 + std::sin(double(j)) + (j % 7 == 0 ? 5.0 : 0.0);
    exact += value[j];
  }
  Clustering c = clusterLights(columns, 12, 9);
  double sum = 0;
  const int trials = 20000;
  for (int t = 0; t < trials; ++t)
    for (const gpu::LightEntry& e : pickRepresentatives(c, columns, lightIndex, 100 + t))
      sum += e.weight * value[e.light - 1000];
  EXPECT_NEAR(sum / trials, exact, 0.01 * exact);
}

TEST(RowColumnClustering, RowPixelsAreOnePerTileInsideTheImage) {
  std::vector<uint32_t> rows = stratifiedRowPixels(64, 32, 128, 3);
  EXPECT_EQ(rows.size(), 128u);  // 16 x 8 tiles
  std::set<uint32_t> tiles;
  for (uint32_t p : rows) {
    ASSERT_LT(p, 64u * 32u);
    tiles.insert((p / 64 / 4) * 16 + (p % 64) / 4);
  }
  EXPECT_EQ(tiles.size(), 128u);
}

class RowColumn : public GpuTest {
 protected:
  GpuScene upload() {
    SceneLoadOptions options;
    options.camera = 1;  // the boxes, the light out of view
    return uploadScene(context(), loadGltf(kCornell, options));
  }

  // What the tests that compare errors render: 2048 lights, 128 rows, 128 columns, small maps.
  static RenderSettings smallSettings() {
    RenderSettings s = presetSettings(Method::RowColumn);
    s.manyLight.lights.count = 2048;
    s.manyLight.shadowMaps.size = 16;
    s.manyLight.direct.samples = 4;
    s.manyLight.rowColumn.rows = 128;
    s.manyLight.rowColumn.columns = 128;
    return s;
  }

  // The mean relMSE against the brute-force image over choice seeds 1 to 3, every render clean.
  double meanRelMse(GpuScene& scene, RenderSettings s, const Image& brute) {
    double sum = 0;
    for (uint32_t seed : {1u, 2u, 3u}) {
      s.manyLight.rowColumn.choiceSeed = seed;
      RenderOutput out = renderSettings(scene, s, brute.width, brute.height);
      expectCleanRender(out);
      EXPECT_EQ(out.methodStats["row_visibility"], s.manyLight.rowColumn.rowVisibility == RowVisibility::Ray ? "ray" : "shadow-map");
      sum += compareImages(out.image, brute).relMse;
    }
    return sum / 3;
  }
};

// Unbiased with respect to instant radiosity's image of the same light set, with and without
// compensation: over independent choices of the projection, the clusters and the representatives (the
// same lights, rows, primary hits and compensation paths), the mean row-column image matches the
// brute-force one in every channel of every 4x4 tile, by a t-test on each with a Bonferroni bound on the
// family (108 tests a case, family-wise significance 1 %). With compensation the clamp is low, so that the
// receivers' gather of the representatives carries much of the light (leaving it out fails this test).
// Visibility by shadow rays, where both images see the same visibility; the near field (near_field.h)
// always sees its pairs through rays, so with shadow maps its image is the brute-force one's but for
// its pairs' visibility: held to the same test without compensation (worst t 1.9), while with
// compensation's low clamp (a near field 4.5 times as wide) and 16^2 maps the difference, 0.2-1 % of a
// tile, is what the test sees (t up to 65; with rays 2.8).
TEST_F(RowColumn, MeanOverChoicesIsTheBruteForceImage) {
  const uint32_t size = 24, tiles = 6, trials = 24;
  GpuScene scene = upload();
  for (auto [visibility, compensate] : {std::pair{VplVisibility::Ray, false}, std::pair{VplVisibility::Ray, true},
                                        std::pair{VplVisibility::ShadowMap, false}}) {
    SCOPED_TRACE(std::string(compensate ? "compensated" : "clamped") +
                 (visibility == VplVisibility::Ray ? ", shadow rays" : ", shadow maps"));
    RenderSettings s = presetSettings(Method::RowColumn);
    s.manyLight.lights.count = 1024;
    s.manyLight.visibility.mode = visibility;
    s.manyLight.shadowMaps.size = 16;
    s.manyLight.direct.samples = 4;
    s.manyLight.compensation.enabled = compensate;
    s.manyLight.compensation.pathsPerHit = 2;
    if (compensate) {  // a clamp 20 times below the automatic one: what compensation adds is then large
      s.manyLight.clamp.clamp = Clamp{ClampMode::Fixed};
      s.manyLight.clamp.clamp->value = automaticClampValue(s.manyLight.lights.count, scene.summary.surfaceArea) / 20;
    }
    s.manyLight.rowColumn.rows = 64;
    s.manyLight.rowColumn.columns = 64;
    RenderOutput brute = renderSettings(scene, everyLight(s), size, size);
    std::vector<Image> means;
    for (uint32_t t = 0; t < trials; ++t) {
      s.manyLight.rowColumn.choiceSeed = 1000 + t;
      RenderOutput out = renderSettings(scene, s, size, size);
      expectCleanRender(out);
      ASSERT_EQ(out.methodStats["vpl_count"], brute.methodStats["vpl_count"]);
      ASSERT_EQ(out.methodStats["columns"].get<uint32_t>(), 64u);
      ASSERT_EQ(out.layers.count("compensation"), compensate ? 1u : 0u);
      ASSERT_GT(out.methodStats["near_field"]["pairs"].get<uint64_t>(), 0u);  // the near field is in the test
      means.push_back(tileMeans(out.image, size / tiles));
    }
    const double tCritical = 4.9;  // two-sided 0.01 / 108 with 23 degrees of freedom
    const WorstT worst = worstTileT(means, tileMeans(brute.image, size / tiles));
    EXPECT_LT(worst.t, tCritical) << worst;
    RecordProperty(std::string(compensate ? "worst_t_compensated" : "worst_t") +
                       (visibility == VplVisibility::Ray ? "_rays" : "_maps"),
                   std::to_string(worst.t));
  }
  destroyGpuScene(context(), scene);
}

// The light model (points | spheres) and the light selection (all | row-column) are independent
// settings: every combination renders the Cornell box, a combination set by options renders what its
// preset renders, and row-column sampling with a column for every light and a row for every pixel
// renders the brute-force image of the same light model, in every channel. Not bit for bit: the
// clustering still merges the few lights whose columns the rows see as zero with others (9 of 711 here),
// one draw of its unbiased estimate, and the near field sees its pairs through rays where the brute force
// uses maps (measured: channel means within 0.23 %, relMSE 3e-5 for points, 3e-7 for spheres).
TEST_F(RowColumn, EveryLightModelAndSelectionMatchesBruteForcePerChannel) {
  GpuScene scene = upload();
  for (LightModel model : {LightModel::Points, LightModel::Spheres}) {
    const bool spheres = model == LightModel::Spheres;
    SCOPED_TRACE(spheres ? "spherical lights" : "point lights");
    RenderSettings all = manyLightSettings(512);
    all.manyLight.model.model = model;
    all.manyLight.shadowMaps.size = 16;
    all.manyLight.direct.samples = 4;
    RenderOutput brute = renderSettings(scene, all, 16, 16);
    expectCleanRender(brute);
    EXPECT_EQ(brute.methodStats["light_model"], spheres ? "vsl" : "vpl");
    EXPECT_EQ(brute.methodStats["light_selection"], "all");
    RenderSettings preset = manyLightSettings(512, spheres ? Method::Vsl : Method::Vpl);
    preset.manyLight.shadowMaps.size = 16;
    preset.manyLight.direct.samples = 4;
    EXPECT_LT(compareImages(renderSettings(scene, preset, 16, 16).image, brute.image).relMse, 1e-10);

    RenderSettings rows = all;
    rows.manyLight.selection.selection = LightSelection::RowColumn;
    rows.manyLight.rowColumn.rows = 256;  // every pixel a row: a column no row sees adds nothing
    rows.manyLight.rowColumn.columns = 4096;  // more than the lights: each its own cluster, weight 1
    RenderOutput clustered = renderSettings(scene, rows, 16, 16);
    expectCleanRender(clustered);
    EXPECT_EQ(clustered.methodStats["light_model"], spheres ? "vsl" : "vpl");
    EXPECT_EQ(clustered.methodStats["light_selection"], "row-column");
    ImageDifference d = compareImages(clustered.image, brute.image);
    RecordProperty(spheres ? "relmse_spheres" : "relmse_points", std::to_string(d.relMse));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.meanRatio[c], 1.0, 5e-3) << "channel " << c;
    EXPECT_LT(d.relMse, 1e-4);
    RenderSettings mrcs = manyLightSettings(512, Method::RowColumn);
    mrcs.manyLight.model.model = model;
    mrcs.manyLight.shadowMaps.size = 16;
    mrcs.manyLight.direct.samples = 4;
    mrcs.manyLight.rowColumn = rows.manyLight.rowColumn;
    EXPECT_LT(compareImages(renderSettings(scene, mrcs, 16, 16).image, clustered.image).relMse, 1e-10);
  }
  destroyGpuScene(context(), scene);
}

// Several samples a pixel: the rows and the clusters are chosen once (at sample 0's hits), every
// sample gathers the representatives and its own near field. With a row for every pixel and a column for
// every light, each sample's image is the brute-force one of the same samples: 3 samples in groups of 2
// and 1, so the near fields of a group's second slot and of a later group are in it (leaving any out, or
// gathering sample 0's pairs for all, fails it: their pairs are much of the light by the walls).
TEST_F(RowColumn, SeveralSamplesAPixelRenderTheBruteForceImageOfTheSameSamples) {
  GpuScene scene = upload();
  RenderSettings all = manyLightSettings(512);
  all.frame.samplesPerPixel = 3;
  all.manyLight.shadowMaps.size = 16;
  all.manyLight.direct.samples = 4;
  RenderOutput brute = renderSettings(scene, all, 16, 16);
  RenderSettings rows = all;
  rows.manyLight.selection.selection = LightSelection::RowColumn;
  rows.manyLight.rowColumn.rows = 256;
  rows.manyLight.rowColumn.columns = 4096;
  ManyLightPlan plan = manyLightPlan(scene, rows, 16, 16);
  ASSERT_TRUE(plan.has(Stage::NearField));
  plan.samplesPerGroup = 2;
  RenderOutput clustered = renderManyLight(context(), pipelines(), scene, plan);
  expectCleanRender(clustered);
  EXPECT_EQ(clustered.samplesPerPixel, 3u);
  EXPECT_EQ(clustered.methodStats["sample_groups"], 2);
  RenderSettings one = rows;
  one.frame.samplesPerPixel = 1;
  const uint64_t oneSampleCandidates =
      renderSettings(scene, one, 16, 16).methodStats["near_field"]["candidates"].get<uint64_t>();
  EXPECT_GT(clustered.methodStats["near_field"]["candidates"].get<uint64_t>(), 2 * oneSampleCandidates);
  ImageDifference d = compareImages(clustered.image, brute.image);
  RecordProperty("relmse", std::to_string(d.relMse));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.meanRatio[c], 1.0, 5e-3) << "channel " << c;
  EXPECT_LT(d.relMse, 1e-4);
  destroyGpuScene(context(), scene);
}

// What the clustering buys: at the same number of rendered columns, the error against the brute-force
// image is well below that of C lights drawn uniformly (weight L / C) or in proportion to their flux
// (the two baselines), each the mean relMSE over three choice seeds. Measured at 64^2 with 4096 lights,
// 256 rows and 256 columns: 0.0010 against 0.012 (flux) and 0.011 (uniform).
TEST_F(RowColumn, ClusteringBeatsUniformAndFluxSelectionAtTheSameColumnCount) {
  GpuScene scene = upload();
  RenderSettings s = smallSettings();
  const Image brute = renderSettings(scene, everyLight(s), 32, 32).image;
  double error[3];
  for (ColumnSelection selection : {ColumnSelection::Clusters, ColumnSelection::Uniform, ColumnSelection::Power}) {
    s.manyLight.rowColumn.columnSelection = selection;
    error[int(selection)] = meanRelMse(scene, s, brute);
  }
  destroyGpuScene(context(), scene);
  RecordProperty("relmse_clusters", std::to_string(error[0]));
  RecordProperty("relmse_uniform", std::to_string(error[1]));
  RecordProperty("relmse_flux", std::to_string(error[2]));
  EXPECT_LT(error[0], 0.5 * error[1]);
  EXPECT_LT(error[0], 0.5 * error[2]);
}

// The near field (near_field.h) takes out the pairs of a light and a receiver close enough to be
// clamped or nearly, whose columns no row predicts: on the corner light (its creases and its hot corner)
// the error against the brute-force image falls with it, each the mean relMSE over three choice seeds
// (measured at 32^2, 8192 lights, 128 rows and columns: 0.013 with it, 0.099 without).
TEST_F(RowColumn, NearFieldTakesTheClosePairsSpikesOut) {
  SceneLoadOptions options;
  GpuScene scene = uploadScene(context(), loadGltf(kCornerLight, options));
  RenderSettings s = smallSettings();
  s.manyLight.lights.count = 8192;
  const Image brute = renderSettings(scene, everyLight(s), 32, 32).image;
  double error[2];
  for (bool nearField : {false, true}) {
    s.manyLight.rowColumn.nearField = nearField;
    error[nearField] = meanRelMse(scene, s, brute);
  }
  destroyGpuScene(context(), scene);
  RecordProperty("relmse_near_field", std::to_string(error[1]));
  RecordProperty("relmse_without", std::to_string(error[0]));
  EXPECT_LT(error[1], 0.5 * error[0]);
}

// The rows' two ways of seeing the lights agree: the clustering from rows seen through maps gives an
// image about as close to brute force as from rows seen through shadow rays.
TEST_F(RowColumn, RowsSeenThroughMapsClusterAlmostAsWellAsThroughRays) {
  GpuScene scene = upload();
  RenderSettings s = smallSettings();
  const Image brute = renderSettings(scene, everyLight(s), 32, 32).image;
  double error[2];
  for (RowVisibility v : {RowVisibility::Ray, RowVisibility::ShadowMap}) {
    s.manyLight.rowColumn.rowVisibility = v;
    error[int(v)] = meanRelMse(scene, s, brute);
  }
  destroyGpuScene(context(), scene);
  RecordProperty("relmse_rows_by_ray", std::to_string(error[0]));
  RecordProperty("relmse_rows_by_map", std::to_string(error[1]));
  EXPECT_LT(error[1], 4 * error[0]);
  EXPECT_LT(error[0], 0.02);
}

// The same settings give the same image, run after run: the clustering reads the lights in the order of
// their keys (path and bounce), not of the slots the light paths' atomics hand out, which differ from run
// to run (before, the channel means of two runs differed by 2-5 %). What is left is the order of float
// sums on the device.
TEST_F(RowColumn, TheSameSettingsGiveTheSameImage) {
  GpuScene scene = upload();
  RenderSettings s = smallSettings();
  Image first = renderSettings(scene, s, 24, 24).image;
  for (int run = 0; run < 2; ++run) {
    ImageDifference d = compareImages(renderSettings(scene, s, 24, 24).image, first);
    EXPECT_LT(d.relMse, 1e-8) << "run " << run;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.meanRatio[c], 1.0, 1e-5) << "run " << run << ", channel " << c;
  }
  destroyGpuScene(context(), scene);
}

// Device memory beyond the light set itself does not depend on the light count: a render with 1M lights
// needs what one with 33k needs, plus 112 bytes for every light slot (the 76-byte light and its 36-byte
// reduced column; a chunk of 16384 slots holds at least 16352 lights).
TEST_F(RowColumn, DeviceMemoryBeyondTheLightsDoesNotGrowWithTheirCount) {
  GpuScene scene = upload();
  RenderSettings s = presetSettings(Method::RowColumn);
  s.manyLight.shadowMaps.size = 8;
  s.manyLight.direct.samples = 1;
  s.manyLight.rowColumn.rows = 16;
  s.manyLight.rowColumn.rowMapSize = 8;
  s.manyLight.rowColumn.columns = 16;
  std::vector<int64_t> beyond;
  for (uint32_t lights : {33000u, 1000000u}) {
    s.manyLight.lights.count = lights;
    context().memory.resetPeak();
    RenderOutput out = renderSettings(scene, s, 8, 8);
    expectCleanRender(out);
    const uint64_t chunks = out.methodStats["light_chunks"].get<uint64_t>();
    EXPECT_GE(out.methodStats["vpl_count"].get<uint64_t>(), lights);
    const uint64_t bytesPerLight = sizeof(gpu::LightRecord) + gpu::MRCS_COLUMN_FLOATS * sizeof(float);
    EXPECT_EQ(out.methodStats["bytes_per_light"].get<uint64_t>(), bytesPerLight);
    const uint64_t perLight = chunks * kDefaultLightChunkCapacity * bytesPerLight;
    RecordProperty("peak_device_memory_" + std::to_string(lights), std::to_string(context().memory.peak));
    beyond.push_back(int64_t(context().memory.peak) - int64_t(perLight));
  }
  destroyGpuScene(context(), scene);
  EXPECT_NEAR(double(beyond[1]), double(beyond[0]), 1 << 20) << beyond[0] << " against " << beyond[1];
}

}  // namespace
}  // namespace manylight::test
