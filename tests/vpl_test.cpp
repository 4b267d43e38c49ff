// Instant radiosity with clamping (--method vpl) against the path tracer, and its hard cases.
#include <cmath>

#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "render/image_compare.h"
#include "render/pt/path_tracer.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {


class InstantRadiosity : public GpuTest {
 protected:
  RenderOutput render(const std::string& path, const RenderSettings& settings, uint32_t size,
                      uint32_t lightChunkCapacity = kDefaultLightChunkCapacity) {
    GpuScene scene = upload(path);
    ManyLightPlan plan = manyLightPlan(scene, settings, size, size);
    plan.lights.chunkCapacity = lightChunkCapacity;
    RenderOutput out = renderManyLight(context(), pipelines(), scene, plan);
    destroyGpuScene(context(), scene);
    expectCleanRender(out);
    return out;
  }

  RenderOutput reference(const std::string& path, uint32_t spp, uint32_t size) {
    GpuScene scene = upload(path);
    RenderSettings settings = presetSettings(Method::PathTracer);
    settings.frame.samplesPerPixel = spp;
    settings.frame.seed = 4242;
    RenderOutput out = renderSettings(scene, settings, size, size);
    destroyGpuScene(context(), scene);
    return out;
  }

  GpuScene upload(const std::string& path) {
    SceneLoadOptions options;
    options.camera = camera;
    return uploadScene(context(), loadGltf(path, options));
  }
  int camera = -1;
};

RenderSettings unclamped(uint32_t vpls) {
  RenderSettings s = presetSettings(Method::Vpl);
  s.manyLight.lights.count = vpls;
  s.manyLight.clamp.clamp = Clamp{ClampMode::Off};
  return s;
}

// Without clamping instant radiosity is consistent: the error against the path tracer falls as the VPL
// count grows. Shadow rays (exact visibility) keep shadow-map resolution out of it; the primary hits and
// direct light use the same seed in all three, so they add the same floor to each error; comparing 4x4
// tile means keeps that floor low. Camera 1 keeps the light out of view: its edge pixels (17 against 0)
// would otherwise be all the error there is.
TEST_F(InstantRadiosity, UnclampedConvergesToThePathTracer) {
  const uint32_t size = 16;
  camera = 1;
  RenderOutput ref = reference(kCornell, 4096, size);
  std::vector<double> errors;
  for (uint32_t vpls : {256u, 1024u, 16384u}) {
    RenderSettings s = unclamped(vpls);
    s.manyLight.visibility.mode = VplVisibility::Ray;
    s.frame.samplesPerPixel = 2;
    s.manyLight.direct.samples = 64;
    RenderOutput out = render(kCornell, s, size);
    // Tile means: VPL error is low-frequency (splotches), while the per-pixel noise of the primary hits
    // and the direct light averages away, so errors between tiles measure the VPL part.
    errors.push_back(compareImages(tileMeans(out.image, 4), tileMeans(ref.image, 4)).rmse);
    RecordProperty("rmse_vpl_" + std::to_string(vpls), std::to_string(errors.back()));
  }
  EXPECT_LT(errors[1], 0.9 * errors[0]) << "256: " << errors[0] << ", 1k: " << errors[1];
  EXPECT_LT(errors[2], 0.9 * errors[1]) << "1k: " << errors[1] << ", 16k: " << errors[2];
}

// Clamping only ever scales contributions down: with the same seed (the same VPLs and hits), the clamped
// image is nowhere brighter, the removed energy is positive and grows as c shrinks.
TEST_F(InstantRadiosity, ClampingRemovesEnergyThatGrowsAsCShrinks) {
  const uint32_t size = 16;
  RenderSettings s = unclamped(1024);
  RenderOutput full = render(kCornell, s, size);
  EXPECT_EQ(full.methodStats["energy_removed_relative"].get<double>(), 0.0);
  double previousRemoved = 0;
  for (float c : {10.0f, 1.0f, 0.1f}) {
    s.manyLight.clamp.clamp = Clamp{ClampMode::Fixed};
    s.manyLight.clamp.clamp->value = c;
    RenderOutput clamped = render(kCornell, s, size);
    double removed = clamped.methodStats["energy_removed_relative"].get<double>();
    SCOPED_TRACE("c = " + std::to_string(c));
    EXPECT_GT(removed, previousRemoved);
    EXPECT_GT(clamped.methodStats["pairs_clamped_fraction"].get<double>(), 0.0);
    for (size_t i = 0; i < full.image.pixels.size(); ++i)
      for (int ch = 0; ch < 3; ++ch) ASSERT_LE(clamped.image.pixels[i][ch], full.image.pixels[i][ch] * (1 + 1e-5f) + 1e-7f);
    // The removed share is what the images lose (removed is relative to the clamped image).
    double lost = 1.0 - imageMean(clamped.image) / imageMean(full.image);
    EXPECT_NEAR(lost, removed / (1 + removed), 0.02);
    previousRemoved = removed;
  }
}

// A near mirror's pixel gathers where its reflection lands (PrimaryHit, --near-mirrors through): on the
// corner light's mirror box the lights in a mirror's narrow lobe are few and their light is mostly
// clamped away, so gathering on the mirror (--near-mirrors gather) loses 14 times as much energy to the
// clamp (measured at 32^2, 1024 lights: 9.6 % against 0.69 %), and the image's mean falls 9 % below the
// compensated one's where through the mirrors it falls 2 % (the compensation tests hold both unbiased).
TEST_F(InstantRadiosity, NearMirrorPixelsGatherWhereTheirReflectionLands) {
  const uint32_t size = 32;
  RenderSettings s = presetSettings(Method::Vpl);
  s.manyLight.lights.count = 1024;
  double removed[2];
  for (bool through : {true, false}) {
    s.manyLight.nearMirrors.through = through;
    RenderOutput out = render(kCornerLight, s, size);
    removed[through] = out.methodStats["energy_removed_relative"].get<double>();
  }
  RecordProperty("energy_removed_through", std::to_string(removed[1]));
  RecordProperty("energy_removed_gather", std::to_string(removed[0]));
  EXPECT_GT(removed[1], 0.0);
  EXPECT_LT(removed[1], 0.25 * removed[0]);
}

// A near-mirror strip (metal, roughness 0.02) in front of a Lambert floor and wall, seen at one primary
// hit a pixel: its pixels follow their one sampled reflection to the wall (--near-mirrors through),
// whose lobe is narrow enough that the point it lands on hardly moves between renders, so a mirror pixel
// is as noisy as the wall pixels it mirrors, not salt and pepper, and as bright as the path tracer says.
// Measured over independent renders, per pixel: the mirror's mean relative variance is at most 2x the
// wall's (seen directly), and each region's mean within 5 % of the path tracer's, per channel. The light
// stands where the strip reflects it away from the wall and out of view: a caustic on the wall seen in
// the mirror is a path (camera, mirror, wall, mirror, light) that only compensation's rare hits carry
// (docs/methods/vpl.md, near mirrors).
TEST_F(InstantRadiosity, ANearMirrorUnderOnePrimaryHitAPixelIsAsNoisyAndBrightAsWhatItMirrors) {
  GltfBuilder b;
  const nlohmann::json mirror = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.9, 0.9, 1}}, {"metallicFactor", 1.0},
                                                           {"roughnessFactor", 0.02}}}};
  b.addMesh({{-3, 0, -2}, {-3, 0, 0.5f}, {3, 0, 0.5f}, {3, 0, -2}}, {0, 1, 2, 0, 2, 3},
            b.addMaterial(lambertMaterial(glm::vec3(0.3f, 0.6f, 0.4f))));
  b.addMesh({{-3, 0, 0.5f}, {-3, 0, 3}, {3, 0, 3}, {3, 0, 0.5f}}, {0, 1, 2, 0, 2, 3}, b.addMaterial(mirror));
  b.addMesh({{-3, 0, -2}, {3, 0, -2}, {3, 3, -2}, {-3, 3, -2}}, {0, 1, 2, 0, 2, 3},
            b.addMaterial(lambertMaterial(glm::vec3(0.7f, 0.5f, 0.3f))));
  b.addPointLight({0, 1.5f, 0}, {1, 1, 1}, 5.0f);
  // 0.2 rad down, 0.9 rad vertical field: rays 0.18 rad or more below the horizon reach the floor before
  // the wall, 0.38 rad or more the strip; the upper 47 % of the image is wall, the lower 30 % mirror.
  b.setCamera({0, 0.8f, 2.5f}, 0.9f, glm::vec4(-0.0998334f, 0, 0, 0.9950042f));
  const std::string path = b.write(tempDir("near-mirror-floor") + "/floor.gltf");
  constexpr uint32_t kSize = 32, kRenders = 6;
  const uint32_t wallEnd = kSize * 35 / 100, mirrorBegin = kSize * 75 / 100;
  GpuScene scene = upload(path);
  RenderSettings pathTraced = presetSettings(Method::PathTracer);
  pathTraced.frame.samplesPerPixel = 1024;
  const Image reference = renderSettings(scene, pathTraced, kSize, kSize).image;
  destroyGpuScene(context(), scene);
  auto regionMean = [&](const Image& image, uint32_t rowBegin, uint32_t rowEnd, int c) {
    double sum = 0;
    for (uint32_t y = rowBegin; y < rowEnd; ++y)
      for (uint32_t x = 0; x < kSize; ++x) sum += image.pixels[y * kSize + x][c];
    return sum / ((rowEnd - rowBegin) * kSize);
  };
  for (bool compensate : {false, true}) {
    SCOPED_TRACE(compensate ? "compensated" : "clamped");
    RenderSettings s = presetSettings(Method::Vpl);
    s.manyLight.lights.count = 256;
    s.manyLight.compensation.enabled = compensate;
    s.frame.samplesPerPixel = 1;
    std::vector<Image> images;
    Image mean = blackImage(kSize, kSize);
    for (uint32_t seed = 1; seed <= kRenders; ++seed) {
      s.frame.seed = seed;
      images.push_back(render(path, s, kSize).image);
      addScaled(mean, images.back(), 1.0 / kRenders);
    }
    // Per pixel and channel: the variance over the renders relative to the squared mean, averaged over rows.
    auto relativeVariance = [&](uint32_t rowBegin, uint32_t rowEnd) {
      double sum = 0;
      size_t terms = 0;
      for (uint32_t y = rowBegin; y < rowEnd; ++y)
        for (uint32_t x = 0; x < kSize; ++x)
          for (int c = 0; c < 3; ++c) {
            const double m = mean.pixels[y * kSize + x][c];
            double square = 0;
            for (const Image& image : images) square += std::pow(image.pixels[y * kSize + x][c] - m, 2);
            if (!(m > 0)) continue;
            sum += square / (kRenders - 1) / (m * m);
            terms++;
          }
      return terms ? sum / terms : 0.0;
    };
    const double wall = relativeVariance(0, wallEnd), floor = relativeVariance(mirrorBegin, kSize);
    RecordProperty(compensate ? "compensated_wall_relative_variance" : "wall_relative_variance", std::to_string(wall));
    RecordProperty(compensate ? "compensated_mirror_relative_variance" : "mirror_relative_variance", std::to_string(floor));
    EXPECT_GT(wall, 0.0);
    EXPECT_LT(floor, 2 * wall) << "wall " << wall << ", mirror " << floor;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(regionMean(mean, 0, wallEnd, c) / regionMean(reference, 0, wallEnd, c), 1.0, 0.05) << c;
      EXPECT_NEAR(regionMean(mean, mirrorBegin, kSize, c) / regionMean(reference, mirrorBegin, kSize, c), 1.0, 0.05) << c;
    }
  }
}

TEST_F(InstantRadiosity, AutomaticClampFollowsTheDocumentedFormula) {
  GpuScene scene = upload(kCornell);
  RenderSettings s = presetSettings(Method::Vpl);
  s.manyLight.lights.count = 4096;
  EXPECT_NEAR(clampValue(manyLightPlan(scene, s, 16, 16), scene.summary), 4096.0 / (M_PI * scene.summary.surfaceArea), 1e-3);
  EXPECT_NEAR(scene.summary.surfaceArea, 5 * 4.0 + 4 * 0.6 * 0.6 + 2 * 0.36 + 4 * 0.6 * 1.2 + 2 * 0.36 + 0.25, 1e-3);
  destroyGpuScene(context(), scene);
}

// Shadow maps against exact shadow rays, pair by pair, on the Cornell box (two box occluders). At 128^2
// texels, at least 99% of (pixel, VPL) pairs must agree; lower resolutions blur shadow edges more
// (measured: docs/measurements.md).
TEST_F(InstantRadiosity, ShadowMapsAgreeWithShadowRays) {
  RenderSettings s = unclamped(256);
  s.manyLight.visibility.mode = VplVisibility::Compare;
  s.manyLight.shadowMaps.size = 128;
  s.manyLight.direct.samples = 1;
  RenderOutput out = render(kCornell, s, 32);
  double mismatch = out.methodStats["visibility_mismatch_fraction"].get<double>();
  RecordProperty("visibility_mismatch_fraction", std::to_string(mismatch));
  EXPECT_GT(out.methodStats["pairs_contributing"].get<double>(), 1e5);
  EXPECT_LT(mismatch, 0.01);
}

// Direct-light pixel samples (--direct-spp): with 16 of them and one gathering sample, the direct light
// is that of the --spp 16 render (sample for sample: same jitter points, same light samples) and the
// gathered light that of one sample, so the image keeps the energy (each channel within 1.5 %) and sits
// nearer the --spp 16 render than the one-sample render does. With compensation, whose direct part goes
// into the image's direct accumulation (weighted by 16, so that the resolve's division by the direct
// light's samples leaves a mean over the one gathering sample), the energy holds too: clamped hard
// (c = 0.02) so that compensation carries a large share of it, and a missing weight would show.
TEST_F(InstantRadiosity, DirectPixelSamplesAddDirectLightOnly) {
  for (bool compensate : {false, true}) {
    SCOPED_TRACE(compensate ? "compensated" : "clamped");
    RenderSettings s = presetSettings(Method::Vpl);
    s.manyLight.lights.count = 256;
    s.manyLight.direct.samples = 1;
    s.frame.seed = 9;
    if (compensate) {
      s.manyLight.compensation.enabled = true;
      s.manyLight.compensation.pathsPerHit = 16;
      s.manyLight.clamp.clamp = Clamp{ClampMode::Fixed};
      s.manyLight.clamp.clamp->value = 0.02f;
    }
    RenderSettings both = s, sixteen = s;
    both.manyLight.direct.pixelSamples = 16;
    sixteen.frame.samplesPerPixel = 16;
    RenderOutput a = render(kCornell, both, 32), b = render(kCornell, sixteen, 32), c = render(kCornell, s, 32);
    if (compensate) {
      double share = a.methodStats["compensation"]["energy_share"].get<double>();
      RecordProperty("compensation_energy_share", std::to_string(share));
      EXPECT_GT(share, 0.1);
    }
    ImageDifference ab = compareImages(a.image, b.image), cb = compareImages(c.image, b.image);
    for (int channel = 0; channel < 3; ++channel) EXPECT_NEAR(ab.meanRatio[channel], 1.0, 0.015) << "channel " << channel;
    EXPECT_LT(ab.relMse, 0.5 * cb.relMse);
  }
}

// The hard cases: VPLs in the corner beside a point light (r -> 0), grazing walls, near-mirror and
// glossy VPLs, with clamping off and on and both emission models. Everything finite and non-negative.
TEST_F(InstantRadiosity, HardCasesStayFiniteAndNonNegative) {
  for (bool diffuse : {false, true})
    for (ClampMode mode : {ClampMode::Off, ClampMode::Auto}) {
      RenderSettings s = unclamped(1024);
      s.manyLight.clamp.clamp = Clamp{mode};
      s.manyLight.model.diffuseEmission = diffuse;
      s.manyLight.direct.samples = 4;
      RenderOutput out = render(kCornerLight, s, 24);
      for (const auto& p : out.image.pixels) ASSERT_TRUE(p.x >= 0 && p.y >= 0 && p.z >= 0);
      EXPECT_GT(imageMean(out.image), 0.0);
    }
}

// VPLs are made, mapped and gathered in bounded batches: device memory does not grow with their count.
TEST_F(InstantRadiosity, DeviceMemoryDoesNotGrowWithTheVplCount) {
  std::vector<uint64_t> peaks;
  for (uint32_t vpls : {1024u, 16384u}) {
    context().memory.resetPeak();
    RenderSettings s = unclamped(vpls);
    s.manyLight.shadowMaps.size = 8;
    s.manyLight.direct.samples = 1;
    RenderOutput out = render(kCornell, s, 8);
    EXPECT_GE(out.methodStats["vpl_count"].get<uint64_t>(), vpls);
    peaks.push_back(context().memory.peak);
  }
  EXPECT_EQ(peaks[0], peaks[1]);
}

// The light set streams its chunks through one chunk's storage: a light count spanning many chunks needs
// the device memory of one. The lights are those of the same light paths whatever the chunking (a path's
// random numbers come from its index), so the image stays that of the one-chunk render, but for the few
// paths where the two stop apart: a light found in the wrong chunk or slot would change it everywhere.
TEST_F(InstantRadiosity, ALightSetSpanningManyChunksUsesTheMemoryOfOne) {
  RenderSettings s = unclamped(4096);
  s.manyLight.shadowMaps.size = 8;
  s.manyLight.direct.samples = 1;
  context().memory.resetPeak();
  RenderOutput oneChunk = render(kCornell, s, 16);
  const uint64_t onePeak = context().memory.peak;
  EXPECT_EQ(oneChunk.methodStats["light_chunks"].get<uint64_t>(), 1u);

  context().memory.resetPeak();
  RenderOutput manyChunks = render(kCornell, s, 16, 512);
  const uint64_t manyPeak = context().memory.peak;
  RecordProperty("light_chunks", std::to_string(manyChunks.methodStats["light_chunks"].get<uint64_t>()));
  EXPECT_GE(manyChunks.methodStats["light_chunks"].get<uint64_t>(), 8u);
  EXPECT_GE(manyChunks.methodStats["vpl_count"].get<uint64_t>(), 4096u);
  EXPECT_LT(manyPeak, onePeak);  // a chunk of 512 lights against one of kDefaultLightChunkCapacity

  s.manyLight.lights.count = 256;  // fewer lights than one small chunk holds: the same memory again
  context().memory.resetPeak();
  RenderOutput fewLights = render(kCornell, s, 16, 512);
  EXPECT_EQ(fewLights.methodStats["light_chunks"].get<uint64_t>(), 1u);
  EXPECT_EQ(context().memory.peak, manyPeak);

  ImageDifference d = compareImages(manyChunks.image, oneChunk.image);
  RecordProperty("relmse_chunked_vs_one_chunk", std::to_string(d.relMse));
  EXPECT_LT(d.relMse, 1e-4);  // measured 9e-6
}

}  // namespace
}  // namespace manylight::test
