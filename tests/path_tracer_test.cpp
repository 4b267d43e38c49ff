// The reference path tracer against closed-form answers, and its convergence on the Cornell box.
#include <cmath>

#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "render/image_compare.h"
#include "render/pt/path_tracer.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

class PathTracer : public GpuTest {
 protected:
  RenderOutput render(const std::string& path, uint32_t spp, uint32_t size, uint32_t seed = 1, uint32_t maxDepth = 0,
                      uint32_t sobolBounces = PathTracerPlan{}.sobolBounces) {
    Scene scene = loadGltf(path);
    GpuScene gpuScene = uploadScene(context(), scene);
    PathTracerPlan settings;
    settings.samplesPerPixel = spp;
    settings.seed = seed;
    settings.maxDepth = maxDepth;
    settings.sobolBounces = sobolBounces;
    settings.width = settings.height = size;
    RenderOutput out = renderPathTraced(context(), pipelines(), gpuScene, settings);
    destroyGpuScene(context(), gpuScene);
    expectCleanRender(out);
    return out;
  }
};

// Inside a closed Lambertian sphere of albedo a that emits Le everywhere (front faces, facing inward),
// radiance is Le / (1 - a) in every direction: the path tracer's white furnace. It holds for any closed
// enclosure, so the facets do not matter, and it needs every bounce (no depth cap) to come out right.
TEST_F(PathTracer, EmissiveFurnaceSphere) {
  for (float albedo : {0.5f, 0.8f}) {
    GltfBuilder b;
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;
    icosphere(2, 1.0f, true, positions, indices);
    b.addMesh(positions, indices, b.addMaterial(lambertMaterial(glm::vec3(albedo), glm::vec3(1.0f))));
    b.setCamera({0.1f, -0.2f, 0.05f}, 1.2f);
    RenderOutput out = render(b.write(tempDir("furnace") + "/furnace.gltf"), 64, 32);
    double expected = 1.0 / (1.0 - albedo);
    SCOPED_TRACE("albedo " + std::to_string(albedo));
    EXPECT_NEAR(imageMean(out.image), expected, 0.01 * expected);
    // No dark seams between facets and no acne: every pixel within its noise (64 spp) of the answer.
    for (const auto& p : out.image.pixels) ASSERT_GT(p.x, 0.5 * expected);
  }
}

// A point light of intensity I at the centre of a closed Lambertian sphere of radius R and albedo a:
// first-bounce radiance a I / (pi R^2), and the enclosure multiplies it by 1 / (1 - a). A fine
// icosphere (5120 facets) stays within 0.3% of the round sphere.
TEST_F(PathTracer, PointLightInsideSphere) {
  const float albedo = 0.5f, intensity = float(M_PI), radius = 1.0f;
  GltfBuilder b;
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  icosphere(4, radius, true, positions, indices);
  b.addMesh(positions, indices, b.addMaterial(lambertMaterial(glm::vec3(albedo))));
  b.addPointLight({0, 0, 0}, {1, 1, 1}, intensity);
  b.setCamera({0, 0, 0}, 1.0f);
  RenderOutput out = render(b.write(tempDir("point-sphere") + "/sphere.gltf"), 64, 24);
  double expected = albedo * intensity / (M_PI * radius * radius) / (1 - albedo);
  EXPECT_NEAR(imageMean(out.image), expected, 0.02 * expected);
}

// Open scenes (no interreflection): a Lambertian floor lit straight from above has L = a E / pi under a
// directional light of irradiance E, and L = a I / (pi h^2) on a spot light's axis at height h.
TEST_F(PathTracer, DirectionalAndSpotLightsMatchClosedForm) {
  const float albedo = 0.5f;
  auto floorScene = [&](const nlohmann::json& light, glm::vec3 lightPosition) {
    GltfBuilder b;
    b.addMesh({{-50, 0, -50}, {-50, 0, 50}, {50, 0, 50}, {50, 0, -50}}, {0, 1, 2, 0, 2, 3},
              b.addMaterial(lambertMaterial(glm::vec3(albedo))));
    b.addLight(light, lightPosition, kLookDown);
    b.setCamera({0, 0.5f, 0}, 0.1f, kLookDown);
    return b;
  };
  GltfBuilder sun = floorScene({{"type", "directional"}, {"intensity", 2.0}}, {0, 5, 0});
  RenderOutput lit = render(sun.write(tempDir("sun") + "/sun.gltf"), 4, 16);
  EXPECT_NEAR(imageMean(lit.image), albedo * 2.0 / M_PI, 1e-3);

  const double height = 1.0, spotIntensity = 10.0;
  GltfBuilder spot = floorScene({{"type", "spot"}, {"intensity", spotIntensity},
                                 {"spot", {{"innerConeAngle", 0.3}, {"outerConeAngle", 0.5}}}}, {0, float(height), 0});
  RenderOutput spotLit = render(spot.write(tempDir("spot") + "/spot.gltf"), 4, 16);
  EXPECT_NEAR(imageMean(spotLit.image), albedo * spotIntensity / (M_PI * height * height), 0.005);
}

// A base-colour texture is decoded from sRGB and multiplies the factor: under a directional light the
// floor's radiance is baseColor * E / pi per channel.
TEST_F(PathTracer, BaseColorTextureIsSrgbDecoded) {
  GltfBuilder b;
  std::vector<uint8_t> texels;
  for (int i = 0; i < 4; ++i) texels.insert(texels.end(), {128, 64, 255, 255});
  nlohmann::json material = lambertMaterial(glm::vec3(1.0f));
  material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", b.addTexture(2, 2, texels)}};
  material["pbrMetallicRoughness"]["baseColorFactor"] = {0.5, 1.0, 1.0, 1.0};
  b.addMesh({{-50, 0, -50}, {-50, 0, 50}, {50, 0, 50}, {50, 0, -50}}, {0, 1, 2, 0, 2, 3}, b.addMaterial(material));
  b.addLight({{"type", "directional"}, {"intensity", 2.0}}, {0, 5, 0}, kLookDown);
  b.setCamera({0, 0.5f, 0}, 0.1f, kLookDown);
  RenderOutput out = render(b.write(tempDir("texture") + "/texture.gltf"), 2, 8);
  auto srgb = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double scale = 2.0 / M_PI;
  EXPECT_NEAR(imageMean(out.image, 0), 0.5 * srgb(128 / 255.0) * scale, 1e-3);
  EXPECT_NEAR(imageMean(out.image, 1), srgb(64 / 255.0) * scale, 1e-3);
  EXPECT_NEAR(imageMean(out.image, 2), 1.0 * scale, 1e-3);
}

TEST_F(PathTracer, SameSeedSameImageOtherSeedOtherNoise) {
  RenderOutput a = render(kCornell, 2, 24, 7), b = render(kCornell, 2, 24, 7), c = render(kCornell, 2, 24, 8);
  EXPECT_EQ(rmse(a.image, b.image), 0.0);
  EXPECT_GT(rmse(a.image, c.image), 0.0);
}

TEST_F(PathTracer, MaxDepthOneShowsOnlyEmitters) {
  RenderOutput out = render(kCornell, 2, 32, 1, 1);
  size_t lit = 0;
  for (const auto& p : out.image.pixels) {
    if (p.x == 0 && p.y == 0 && p.z == 0) continue;
    lit++;  // light seen directly (edge pixels partly): the emission's colour 17 : 12 : 4, no wall colour
    EXPECT_LE(p.x, 17.0f + 1e-3f);
    EXPECT_NEAR(p.y / p.x, 12.0f / 17.0f, 1e-4f);
    EXPECT_NEAR(p.z / p.x, 4.0f / 17.0f, 1e-4f);
  }
  EXPECT_GT(lit, 0u);
  EXPECT_LT(lit, out.image.pixels.size() / 10);
}

// Monte Carlo error falls as 1/sqrt(spp): against a high-sample reference, quadrupling the samples
// twice (4 -> 16 -> 64) should divide the RMSE by about 2 each time. The fitted log-log slope must be
// within [-0.62, -0.38] of the ideal -0.5 (the reference's own noise flattens it slightly). Independent
// samples: the rate is Monte Carlo's (the Sobol' sampler's may be steeper, and is tested below).
TEST_F(PathTracer, CornellBoxErrorFallsAsInverseSqrtSpp) {
  const uint32_t size = 48;
  RenderOutput reference = render(kCornell, 1024, size, 1000, 0, 0);
  std::vector<double> logSpp, logError;
  for (uint32_t spp : {4u, 16u, 64u}) {
    RenderOutput out = render(kCornell, spp, size, spp, 0, 0);
    double error = rmse(out.image, reference.image);
    logSpp.push_back(std::log(double(spp)));
    logError.push_back(std::log(error));
    RecordProperty("rmse_spp_" + std::to_string(spp), std::to_string(error));
  }
  double slope = (logError.back() - logError.front()) / (logSpp.back() - logSpp.front());
  EXPECT_GT(slope, -0.62);
  EXPECT_LT(slope, -0.38);
  EXPECT_LT(logError[1], logError[0]);
  EXPECT_LT(logError[2], logError[1]);
  // The reference is not black and not blown out: the box is lit as intended.
  EXPECT_GT(imageMean(reference.image), 0.1);
  EXPECT_LT(imageMean(reference.image), 10.0);
}

// The Sobol' sampler (the default: the first bounces' light points and BRDF directions) against
// independent samples on the Cornell box. Unbiased: the mean of 12 renders of each, 16 spp, agrees in
// every channel of every 8x8 tile by a two-sample t-test, Bonferroni-bounded over the 108 tests
// (family-wise significance 1 %). Better: at 64 spp its relMSE against a 1024-spp reference, the mean
// over 4 seeds, is below 0.85 of the independent sampler's (measured: 0.0042 against 0.0056, 0.75; over
// 8 seeds against a 4096-spp reference, 0.69-0.77 seed by seed; at 128^2 and 128-320 spp, 0.61-0.63).
TEST_F(PathTracer, SobolSamplerIsUnbiasedAndBeatsIndependentSamples) {
  const uint32_t size = 48, tile = 8, renders = 12, sobol = PathTracerPlan{}.sobolBounces;
  ASSERT_GT(sobol, 0u);
  std::vector<Image> tiles[2];  // [0] independent, [1] Sobol'
  for (uint32_t i = 0; i < renders; ++i)
    for (int q = 0; q < 2; ++q) tiles[q].push_back(tileMeans(render(kCornell, 16, size, 500 + i, 0, q ? sobol : 0).image, tile));
  const double tCritical = 4.9;  // two-sided 0.01 / 108, about 22 degrees of freedom (Welch)
  double worst = 0;
  for (size_t p = 0; p < tiles[0][0].pixels.size(); ++p)
    for (int c = 0; c < 3; ++c) {
      double mean[2], variance[2];
      for (int q = 0; q < 2; ++q) {
        double sum = 0, sum2 = 0;
        for (const Image& t : tiles[q]) sum += t.pixels[p][c], sum2 += double(t.pixels[p][c]) * t.pixels[p][c];
        mean[q] = sum / renders;
        variance[q] = std::max(0.0, (sum2 - renders * mean[q] * mean[q]) / (renders - 1));
      }
      const double standardError = std::sqrt((variance[0] + variance[1]) / renders) + 1e-6 * std::abs(mean[0]);
      const double t = std::abs(mean[1] - mean[0]) / standardError;
      worst = std::max(worst, t);
      EXPECT_LT(t, tCritical) << "tile " << p << " channel " << c << ": " << mean[1] << " against " << mean[0];
    }
  RecordProperty("worst_t", std::to_string(worst));

  const Image reference = render(kCornell, 1024, size, 1000, 0, 0).image;
  double error[2] = {0, 0};
  for (uint32_t seed = 1; seed <= 4; ++seed)
    for (int q = 0; q < 2; ++q) error[q] += compareImages(render(kCornell, 64, size, seed, 0, q ? sobol : 0).image, reference).relMse / 4;
  RecordProperty("relmse_independent", std::to_string(error[0]));
  RecordProperty("relmse_sobol", std::to_string(error[1]));
  EXPECT_LT(error[1], 0.85 * error[0]);
}

}  // namespace
}  // namespace manylight::test
