// Virtual spherical lights (--method vsl, mrcs --light-model vsl): the cone integral of vsl.glsl against
// brute-force integration (vsl_probe.comp), and renders of the VSL scenes against the path tracer.
#include <cmath>
#include <random>

#include "gpu/buffers.h"
#include "shaders/eval/eval_types.h"
#include "scene/gltf_loader.h"
#include "render/image_compare.h"
#include "gpu/pass_runner.h"
#include "test_support.h"

namespace manylight::test {
namespace {

// ---- the cone integral ---------------------------------------------------------------------------

struct Lobe {
  float roughness = 0.5f;
  float anisotropy = 0.0f;
  float metallic = 0.0f;
  glm::vec3 color{0.8f, 0.5f, 0.2f};
  bool diffuseOnly = false;
};

// The shader's alphaFromRoughness (brdf.glsl), as KHR_materials_anisotropy defines it.
glm::vec2 alphaOf(const Lobe& lobe) {
  float alpha = std::max(lobe.roughness * lobe.roughness, 1e-3f);
  return {alpha + (1.0f - alpha) * lobe.anisotropy * lobe.anisotropy, alpha};
}

glm::vec3 tangentOf(glm::vec3 n, float angle) {
  glm::vec3 helper = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  glm::vec3 t = glm::normalize(glm::cross(helper, n)), b = glm::cross(n, t);
  return std::cos(angle) * t + std::sin(angle) * b;
}

gpu::VslProbeEnd end(glm::vec3 position, glm::vec3 normal, float tangentAngle, glm::vec3 fixedDirection, const Lobe& lobe) {
  normal = glm::normalize(normal);
  return {position, normal, tangentOf(normal, tangentAngle), glm::normalize(fixedDirection), lobe.color,
          lobe.metallic, alphaOf(lobe), 1.0f, lobe.diffuseOnly ? 1u : 0u};
}

glm::vec3 mirror(glm::vec3 d, glm::vec3 n) { return 2.0f * glm::dot(d, n) * n - d; }  // d, n unit

struct Config {
  std::string name;
  gpu::VslProbeInput input;
  bool checkAgainstQuadrature = true;  // false: only finite and non-negative (no resolvable integral)
};

// The receiver at the origin facing +z, the light at `offset` facing `lightNormal`.
Config config(const std::string& name, glm::vec3 offset, glm::vec3 lightNormal, float radius, glm::vec3 wo,
              glm::vec3 incident, const Lobe& receiver, const Lobe& light, float tangentX = 0.3f, float tangentP = 1.1f) {
  gpu::VslProbeInput in{};
  in.receiver = end(glm::vec3(0.0f), glm::vec3(0, 0, 1), tangentX, wo, receiver);
  in.light = end(offset, lightNormal, tangentP, incident, light);
  in.radius = radius;
  in.seed = 7;
  return {name, in};
}

std::vector<Config> configurations() {
  std::vector<Config> configs;
  std::mt19937 rng(2009);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto hemisphere = [&](glm::vec3 n, float minCos) {  // a random unit direction with dot(n, d) >= minCos
    for (;;) {
      glm::vec3 d(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
      float len = glm::length(d);
      if (len > 1 || len < 1e-3f) continue;
      d /= len;
      if (glm::dot(d, n) >= minCos) return d;
    }
  };
  const float roughness[] = {0.1f, 0.25f, 0.5f, 1.0f};
  const float anisotropy[] = {0.0f, 0.5f, 0.9f};
  for (int i = 0; i < 12; ++i) {
    glm::vec3 toLight = hemisphere({0, 0, 1}, 0.15f);
    float dist = 0.5f + 2.0f * u(rng);
    glm::vec3 offset = toLight * dist;
    glm::vec3 lightNormal = hemisphere(-toLight, 0.1f);
    Lobe rx{roughness[i % 4], anisotropy[i % 3], float(i % 2), {u(rng), u(rng), u(rng)}};
    Lobe lp{roughness[(i + 1) % 4], anisotropy[(i + 2) % 3], float((i / 2) % 2), {u(rng), u(rng), u(rng)}};
    float radius = dist * (0.05f + 0.5f * u(rng));
    configs.push_back(config("random " + std::to_string(i), offset, lightNormal, radius, hemisphere({0, 0, 1}, 0.05f),
                             hemisphere(lightNormal, 0.05f), rx, lp, 6.28f * u(rng), 6.28f * u(rng)));
  }
  const glm::vec3 axis = glm::normalize(glm::vec3(0.4f, 0.2f, 1.0f)), offset = 1.5f * axis;
  const glm::vec3 lightNormal = glm::normalize(-axis + glm::vec3(0.3f, 0.0f, 0.0f));
  const Lobe mirrorLobe{0.0f, 0.0f, 1.0f, {0.9f, 0.6f, 0.3f}}, glossy{0.3f, 0.7f, 1.0f, {0.3f, 0.8f, 0.5f}};
  const Lobe diffuse{1.0f, 0.0f, 0.0f, {0.7f, 0.2f, 0.4f}};
  // Mirror directions aimed along the axis, so that each near-mirror lobe (alpha 1e-3) lies in the cone.
  const glm::vec3 woMirror = mirror(axis, {0, 0, 1}), incidentMirror = mirror(-axis, lightNormal);
  const glm::vec3 wo = glm::normalize(glm::vec3(-0.2f, 0.5f, 1.0f)), incident = glm::normalize(lightNormal + glm::vec3(0.2f, 0.4f, 0.0f));
  configs.push_back(config("near-mirror receiver", offset, lightNormal, 0.3f, woMirror, incident, mirrorLobe, glossy));
  configs.push_back(config("near-mirror light", offset, lightNormal, 0.3f, wo, incidentMirror, glossy, mirrorLobe));
  configs.push_back(config("near-mirror at both ends", offset, lightNormal, 0.3f, woMirror, incidentMirror, mirrorLobe, mirrorLobe));
  configs.push_back(config("anisotropic at both ends", offset, lightNormal, 0.6f, wo, incident,
                           Lobe{0.4f, 0.95f, 1.0f, {0.9f, 0.9f, 0.2f}}, Lobe{0.2f, 0.8f, 1.0f, {0.2f, 0.6f, 0.9f}}, 0.0f, 2.0f));
  configs.push_back(config("diffuse-only emission", offset, lightNormal, 0.3f, wo, incident, glossy,
                           Lobe{0.3f, 0.0f, 0.0f, {0.6f, 0.6f, 0.2f}, true}));
  configs.push_back(config("receiver inside the sphere", offset, lightNormal, 2.0f, wo, incident, glossy, diffuse));
  configs.push_back(config("huge radius", offset, lightNormal, 1000.0f, wo, incident, diffuse, glossy));
  configs.push_back(config("tiny radius", offset, lightNormal, 1e-4f, wo, incident, diffuse, diffuse));
  configs.push_back(config("grazing receiver and light", glm::vec3(2.0f, 0.0f, 0.05f), glm::normalize(glm::vec3(-1.0f, 0.0f, 0.03f)),
                           0.2f, glm::normalize(glm::vec3(-1.0f, 0.1f, 0.01f)), glm::normalize(glm::vec3(-0.05f, 1.0f, 0.0f)),
                           glossy, glossy));
  configs.push_back(config("sphere mostly below the horizon", glm::vec3(1.0f, 0.0f, 0.1f), glm::normalize(glm::vec3(-1.0f, 0.0f, 0.5f)),
                           0.5f, wo, glm::vec3(0, 0, 1), diffuse, diffuse));
  Config coincident = config("coincident x and p", glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.1f, wo, glm::vec3(0, 0, 1), glossy, diffuse);
  configs.push_back(coincident);
  Config facing = config("coincident x and p, facing", glm::vec3(0.0f), glm::vec3(0, 0, -1), 0.1f, wo, glm::vec3(0, 0, -1), glossy, diffuse);
  configs.push_back(facing);
  return configs;
}

struct IntegralResult {
  glm::dvec3 mean{0}, standardError{0};
  uint32_t nonFinite = 0, negative = 0;
  glm::dvec3 quadrature{0};
};

constexpr uint32_t kThreadsPerProbe = 64;

std::vector<IntegralResult> runVslProbes(std::vector<gpu::VslProbeInput> inputs, uint32_t samplesPerStrategy,
                                         uint32_t estimatesPerThread, uint32_t quadratureSize) {
  VulkanContext& ctx = context();
  const Pipeline& pipeline = pipelines().get("vsl_probe");
  const uint32_t n = uint32_t(inputs.size());
  for (auto& in : inputs) {
    in.samplesPerStrategy = samplesPerStrategy;
    in.estimatesPerThread = estimatesPerThread;
  }
  Buffer in = createBufferWith<gpu::VslProbeInput>(ctx, inputs, "vsl probe inputs");
  Buffer out = createBuffer(ctx, sizeof(gpu::VslProbeOutput) * n * kThreadsPerProbe, "vsl probe outputs");
  Buffer rows = createBuffer(ctx, sizeof(glm::vec4) * n * std::max(quadratureSize, 1u), "vsl probe quadrature");
  PassRunner runner(ctx);
  auto run = [&](uint32_t mode, uint32_t threads) {
    runner.run("vsl_probe", [&](VkCommandBuffer cmd) {
      gpu::VslProbePush push{in.address, out.address, rows.address, n, mode, kThreadsPerProbe, quadratureSize};
      dispatch(cmd, pipeline, threads, push);
    });
  };
  run(gpu::VSL_PROBE_ESTIMATE, n * kThreadsPerProbe);
  if (quadratureSize) run(gpu::VSL_PROBE_QUADRATURE, n * quadratureSize);
  auto parts = downloadAll<gpu::VslProbeOutput>(ctx, out, size_t(n) * kThreadsPerProbe);
  auto quadrature = quadratureSize ? downloadAll<glm::vec4>(ctx, rows, size_t(n) * quadratureSize) : std::vector<glm::vec4>{};
  std::vector<IntegralResult> results(n);
  const double count = double(kThreadsPerProbe) * estimatesPerThread;
  for (uint32_t p = 0; p < n; ++p) {
    glm::dvec3 sum(0), squares(0);
    for (uint32_t t = 0; t < kThreadsPerProbe; ++t) {
      const auto& part = parts[p * kThreadsPerProbe + t];
      sum += glm::dvec3(part.sum);
      squares += glm::dvec3(part.sumSquares);
      results[p].nonFinite += part.nonFinite;
      results[p].negative += part.negative;
    }
    results[p].mean = sum / count;
    glm::dvec3 variance = glm::max(squares / count - results[p].mean * results[p].mean, glm::dvec3(0));
    results[p].standardError = glm::sqrt(variance / count);
    for (uint32_t r = 0; r < quadratureSize; ++r) results[p].quadrature += glm::dvec3(glm::vec3(quadrature[p * quadratureSize + r]));
  }
  return results;
}

std::vector<gpu::VslProbeInput> inputsOf(const std::vector<Config>& configs) {
  std::vector<gpu::VslProbeInput> inputs;
  for (const Config& c : configs) inputs.push_back(c.input);
  return inputs;
}

class VslIntegral : public GpuTest {};

// The estimator's mean (16384 estimates of 3 directions each) against a 2048 x 2048 midpoint rule over the
// cone, channel by channel: within 5 standard errors plus 1% (the quadrature's own error on the sharpest
// lobes, alpha = 1e-3 over a 0.2 rad cone, is below that: 2048 cells span the cone's angle).
TEST_F(VslIntegral, EstimatorMatchesBruteForceIntegration) {
  const std::vector<Config> configs = configurations();
  std::vector<IntegralResult> results = runVslProbes(inputsOf(configs), 1, 256, 2048);
  for (size_t i = 0; i < configs.size(); ++i) {
    SCOPED_TRACE(configs[i].name);
    const IntegralResult& r = results[i];
    if (std::getenv("VSL_PROBE_PRINT"))
      std::printf("%-36s mean %.5g %.5g %.5g  se %.2g  quadrature %.5g %.5g %.5g\n", configs[i].name.c_str(), r.mean.x,
                  r.mean.y, r.mean.z, r.standardError.x, r.quadrature.x, r.quadrature.y, r.quadrature.z);
    EXPECT_EQ(r.nonFinite, 0u);
    EXPECT_EQ(r.negative, 0u);
    for (int c = 0; c < 3; ++c) {
      double tolerance = 5 * r.standardError[c] + 0.01 * r.quadrature[c] + 1e-9;
      EXPECT_NEAR(r.mean[c], r.quadrature[c], tolerance) << "channel " << c << ", standard error " << r.standardError[c];
    }
  }
  // The cases with something to integrate did integrate something (a test of the test).
  for (size_t i = 0; i + 2 < configs.size(); ++i) EXPECT_GT(results[i].quadrature.x + results[i].quadrature.y, 0.0) << configs[i].name;
  // Coincident on one surface: p emits below x's horizon only; facing: half of it is seen.
  EXPECT_EQ(results[configs.size() - 2].mean.x, 0.0);
  EXPECT_GT(results[configs.size() - 1].mean.x, 0.0);
}

// 1, 4 and 16 directions per strategy estimate the same mean (unbiased at any sample count), and more
// directions mean less variance.
TEST_F(VslIntegral, MeanDoesNotDependOnTheSampleCount) {
  std::vector<Config> configs = configurations();
  configs.resize(6);  // random ones: anisotropic, metallic and dielectric lobes
  std::vector<gpu::VslProbeInput> inputs = inputsOf(configs);
  std::vector<IntegralResult> one = runVslProbes(inputs, 1, 256, 0), four = runVslProbes(inputs, 4, 64, 0),
                              sixteen = runVslProbes(inputs, 16, 16, 0);
  for (size_t i = 0; i < configs.size(); ++i) {
    SCOPED_TRACE(configs[i].name);
    for (int c = 0; c < 3; ++c) {
      double se = std::hypot(one[i].standardError[c], sixteen[i].standardError[c]);
      EXPECT_NEAR(one[i].mean[c], sixteen[i].mean[c], 5 * se + 1e-9);
      EXPECT_NEAR(four[i].mean[c], sixteen[i].mean[c], 5 * std::hypot(four[i].standardError[c], sixteen[i].standardError[c]) + 1e-9);
      // Per estimate, 16 stratified directions spread no more than 16 independent ones would (1/4 of one
      // direction's spread), with room for the estimated spreads' own noise.
      double spreadOne = one[i].standardError[c] * std::sqrt(64.0 * 256), spreadSixteen = sixteen[i].standardError[c] * std::sqrt(64.0 * 16);
      EXPECT_LT(spreadSixteen * 4, spreadOne * 1.3 + 1e-12);
    }
  }
}

// ---- renders against the path tracer --------------------------------------------------------------

RenderOutput renderWith(const std::string& scene, const std::string& args, uint32_t width, uint32_t height) {
  GpuScene gpuScene = uploadScene(context(), loadGltf(scenePath(scene)));
  MethodRun run = runArgs(gpuScene, args, width, height);
  destroyGpuScene(context(), gpuScene);
  expectCleanRender(run.output);
  return run.output;
}

// Per channel, the sum over rows [0, rows) of the image.
glm::dvec3 energyOfRows(const Image& image, uint32_t rows) {
  glm::dvec3 sum(0);
  for (uint32_t y = 0; y < rows; ++y)
    for (uint32_t x = 0; x < image.width; ++x) sum += glm::dvec3(glm::vec3(image.pixels[y * image.width + x]));
  return sum;
}

// The error of a render against the reference where blur shows: the relative MSE of 4 x 4 tile means (the
// path tracer's own noise averaged down by 16).
double tileError(const Image& image, const Image& reference) {
  return compareImages(tileMeans(image, 4), tileMeans(reference, 4)).relMse;
}

const std::string kConcertHall = "concert-hall.gltf";
constexpr uint32_t kHallWidth = 48, kHallHeight = 36;
constexpr uint32_t kHallWallRows = kHallHeight * 6 / 10;  // make_concert_hall.py: only the curved wall there

const Image& concertHallReference() {
  static const Image reference = renderWith(kConcertHall, "--method pt --spp 1024", kHallWidth, kHallHeight).image;
  return reference;
}

class VslScenes : public GpuTest {};

// The concert hall's walls are metal with no diffuse component: all the light they reflect is glossy.
// Over two seeds (the light paths' own randomness moves one render's total by up to 15 % at 4096 lights:
// seeds 1, 2, 3 measured 0.92, 1.00, 1.15 of the reference), VSLs keep the walls' light within 10 % of the
// path tracer in every channel (measured 0.96); VPLs with diffuse-only emission keep almost none of it
// (below a fifth: measured 0.03 to 0.06); and the VSLs' error per pixel is below the clamped VPLs' at
// the same seeds (measured 0.062 against 0.079, summed over the two).
TEST_F(VslScenes, ConcertHallWallsKeepTheirGlossyLight) {
  const Image& reference = concertHallReference();
  const glm::dvec3 wallsReference = energyOfRows(reference, kHallWallRows);
  glm::dvec3 vslRatio(0);
  double vslError = 0, clampedError = 0;
  for (const char* seed : {"1", "2"}) {
    const std::string seeded = std::string(" --lights 4096 --seed ") + seed;
    Image vsl = renderWith(kConcertHall, "--method vsl" + seeded, kHallWidth, kHallHeight).image;
    Image clamped = renderWith(kConcertHall, "--method vpl" + seeded, kHallWidth, kHallHeight).image;
    vslRatio += energyOfRows(vsl, kHallWallRows) / wallsReference / 2.0;
    vslError += compareImages(vsl, reference).relMse;
    clampedError += compareImages(clamped, reference).relMse;
  }
  Image diffuse = renderWith(kConcertHall, "--method vpl --lights 4096 --vpl-emission diffuse", kHallWidth, kHallHeight).image;
  glm::dvec3 diffuseRatio = energyOfRows(diffuse, kHallWallRows) / wallsReference;
  std::printf("concert hall walls / reference: vsl %.3f %.3f %.3f, diffuse-emission vpl %.3f %.3f %.3f; "
              "relMSE (sum of 2 seeds) vsl %.4f clamped vpl %.4f\n", vslRatio.x, vslRatio.y, vslRatio.z,
              diffuseRatio.x, diffuseRatio.y, diffuseRatio.z, vslError, clampedError);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(vslRatio[c], 1.0, 0.1) << "channel " << c;
    EXPECT_LT(diffuseRatio[c], 0.2) << "channel " << c;
  }
  EXPECT_LT(vslError, clampedError);
}

// The spheres shrink as the light count grows, and the blur with them: the error against the path tracer
// falls from 1k to 4k to 16k lights. Each image is first scaled to the reference's mean, per channel: the
// light paths' randomness moves a render's total by several per cent (the energy test above bounds it),
// and would hide the blur, which is what converges here.
TEST_F(VslScenes, ConcertHallBlurConvergesWithTheLightCount) {
  const Image& reference = concertHallReference();
  std::vector<double> errors;
  for (uint32_t lights : {1024u, 4096u, 16384u}) {
    Image image = renderWith(kConcertHall, "--method vsl --lights " + std::to_string(lights), kHallWidth, kHallHeight).image;
    for (int c = 0; c < 3; ++c) {
      double scale = imageMean(reference, c) / imageMean(image, c);
      for (auto& p : image.pixels) p[c] *= float(scale);
    }
    errors.push_back(tileError(image, reference));
    std::printf("concert hall, %u VSLs: tile relMSE after mean matching %.5f\n", lights, errors.back());
  }
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[2], errors[1]);
}

// The hard cases in whole renders, with and without row-column sampling: near-mirror lobes (alpha 1e-3:
// the kitchen's splash panel, the tableau's mirror) at both ends, strongly anisotropic lobes, receivers
// inside spheres (every light's neighbourhood), spheres of a single neighbour's distance (tiny) and of the
// 64th's (huge: most receivers inside), grazing views of the side walls. expectCleanRender fails on any
// non-finite or negative sample and on any non-finite pixel.
TEST_F(VslScenes, HardCasesRenderFiniteAndNonNegative) {
  for (const char* scene : {"kitchen.gltf", "anisotropic-tableau.gltf", "corner-light.gltf"}) {
    for (const char* args : {"--method vsl --lights 512", "--method vsl --lights 512 --vsl-k 1",
                             "--method vsl --lights 256 --vsl-k 64 --vsl-samples 4",
                             "--method mrcs --light-model vsl --lights 1024 --rows 32 --columns 64",
                             "--method mrcs --light-model vsl --lights 1024 --rows 32 --columns 64 --vsl-k 1"}) {
      SCOPED_TRACE(std::string(scene) + " " + args);
      RenderOutput out = renderWith(scene, args, 24, 24);
      EXPECT_GT(imageMean(out.image), 0.0);
    }
  }
}

// Row-column sampling clusters spherical lights as well as point lights: its image is an unbiased
// estimate of the same VSL light set's full sum, so with a column per 8 lights it lands near --method
// vsl's image (the same seed: the same lights and radii). Measured: relMSE 0.012, means within 0.2 %.
TEST_F(VslScenes, RowColumnSamplingOfSphericalLightsApproachesTheFullSum) {
  const std::string lights = " --lights 2048 --seed 3";
  Image full = renderWith(kConcertHall, "--method vsl" + lights, kHallWidth, kHallHeight).image;
  Image clustered = renderWith(kConcertHall, "--method mrcs --light-model vsl --rows 128 --columns 256" + lights,
                               kHallWidth, kHallHeight).image;
  ImageDifference d = compareImages(clustered, full);
  std::printf("mrcs --light-model vsl against vsl, 2048 lights: relMSE %.4f, mean ratio %.3f %.3f %.3f\n", d.relMse,
              d.meanRatio[0], d.meanRatio[1], d.meanRatio[2]);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.meanRatio[c], 1.0, 0.05) << "channel " << c;
  EXPECT_LT(d.relMse, 0.05);
}

}  // namespace
}  // namespace manylight::test
