#include "render/pt/path_tracer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "gpu/stopwatch.h"
#include "render/progressive.h"
#include "render/render_common.h"
#include "shaders/lib/emitter_tree_types.h"
#include "shaders/pt/pt_types.h"

namespace manylight {
namespace {

// A submission should take about this long: short enough that none runs for long (GPU watchdogs, a
// responsive progress bar), long enough that submit-and-wait overhead stays small.
constexpr double kTargetSubmissionMs = 150.0;
constexpr uint32_t kMaxSamplesPerSubmission = 256;
// Next chunk size: scale toward the target time, at most doubling so one slow chunk cannot run away.
uint32_t nextChunkSamples(uint32_t current, double lastMs) {
  double scaled = lastMs > 0 ? current * kTargetSubmissionMs / lastMs : current * 2.0;
  return std::clamp(uint32_t(scaled), 1u, std::min(current * 2, kMaxSamplesPerSubmission));
}

}  // namespace

const OptionTable<PathTracerSettings>& PathTracerSettings::options() {
  static const OptionTable<PathTracerSettings> table = {
      integerOption("--max-depth", &PathTracerSettings::maxDepth, 0, 1024, "N",
                    "maximum path segments from the camera; 0 = unlimited (Russian roulette)"),
      choiceOption("--sampler", &PathTracerSettings::sampler, {{"sobol", Sampler::Sobol}, {"independent", Sampler::Independent}},
                   "the first bounces' light points and BRDF directions: Owen-scrambled Sobol' points, or independent"),
      choiceOption("--light-sampler", &PathTracerSettings::lightSampler,
                   {{"auto", LightSampler::Auto}, {"power", LightSampler::Power}, {"tree", LightSampler::Tree}},
                   "how next-event estimation picks a light: by power, or the emitters (triangles, points, spots) "
                   "through a light tree by their importance at the shading point; auto: the tree from " +
                       std::to_string(kLightTreeMinLights) + " such lights on"),
  };
  return table;
}

PathTracerPlan planPathTracer(const FrameSettings& frame, const PathTracerSettings& settings, const SceneFeatures& scene,
                              const std::optional<ProgressiveIteration>& iteration) {
  PathTracerPlan plan;
  plan.place(frame.film());
  plan.samplesPerPixel = frame.samplesPerPixel.value_or(kDefaultPathTracerSpp);
  plan.seed = frame.seed;
  plan.maxDepth = settings.maxDepth;
  if (settings.sampler == Sampler::Independent) plan.sobolBounces = 0;
  plan.iterationPixels = iterationPixelSamples(iteration, plan.samplesPerPixel);
  chooseLightSampler(plan, settings.lightSampler, scene);
  return plan;
}

void chooseLightSampler(PathTracerPlan& plan, LightSampler sampler, const SceneFeatures& scene) {
  const uint64_t finiteLights = scene.emissiveTriangles + scene.pointLights + scene.spotLights;
  const std::string emitters = std::to_string(finiteLights) + (finiteLights == 1 ? " emitter" : " emitters");
  plan.lightSamplerReason.clear();
  if (sampler != LightSampler::Auto) {
    plan.lightTree = finiteLights > 0 && sampler == LightSampler::Tree;
  } else if (finiteLights < kLightTreeMinLights) {
    plan.lightTree = false;
    plan.lightSamplerReason = emitters + ", fewer than " + std::to_string(kLightTreeMinLights);
  } else {
    plan.lightTree = scene.brightestLightsShare < kLightTreeMaxBrightestShare;
    plan.lightSamplerReason = emitters + ", the brightest 1 % carrying " +
                              std::to_string(int(std::lround(100 * scene.brightestLightsShare))) + " % of their power";
  }
}

std::string describePlan(const PathTracerPlan& plan) {
  std::string lights = plan.lightTree ? "lights through the light tree" : "lights by power";
  if (!plan.lightSamplerReason.empty()) lights += ": " + plan.lightSamplerReason;
  return std::string(passName(Pass::TracePaths)) + " (" + std::to_string(plan.samplesPerPixel) + " spp, " + lights +
         "), " + passName(Pass::ResolveImage);
}

RenderOutput renderPathTraced(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const PathTracerPlan& settings,
                              const ProgressFn& progress) {
  auto start = std::chrono::steady_clock::now();
  const uint32_t width = settings.width, height = settings.height;
  const uint32_t pixelCount = width * height;
  setFilm(ctx, scene, settings.film());
  std::vector<SpecConstant> constants = sceneFeatureConstants(scene);
  constants.push_back({gpu::SPEC_LIGHT_TREE, settings.lightTree ? 1u : 0u});
  const Pipeline& trace = pipelines.get(passShader(Pass::TracePaths), constants);

  Buffer accumulation = createBuffer(ctx, sizeof(glm::vec4) * pixelCount, "accumulation");
  PassRunner runner(ctx);
  CounterBuffer counters(ctx, runner);
  runner.recordSetup([&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, accumulation.buffer, 0, VK_WHOLE_SIZE, 0); });
  uint32_t chunk = 1;
  for (uint32_t sample = 0; sample < settings.samplesPerPixel;) {
    uint32_t count = std::min(chunk, settings.samplesPerPixel - sample);
    double ms = runner.run(passName(Pass::TracePaths), [&](VkCommandBuffer cmd) {
      for (uint32_t s = sample; s < sample + count; ++s) {
        forEachPixelRange(pixelCount, [&](uint32_t first, uint32_t count) {
          gpu::PathTracePush push{};
          push.scene = scene.sceneData.address;
          push.accumulation = accumulation.address;
          push.counters = counters.address();
          push.pixelOffset = first;
          push.pixelCount = count;
          push.sampleIndex = s;
          push.seed = settings.seed;
          push.maxDepth = settings.maxDepth;
          push.rouletteDepth = settings.rouletteDepth;
          push.pixelSamples = renderPixelSamples(settings.iterationPixels, settings.seed);
          push.sobolBounces = settings.sobolBounces;
          dispatch(cmd, trace, count, push, scene.sceneTexels.set());
        });
        computeBarrier(cmd);  // sample s + 1 adds to the same accumulation texels
      }
    });
    sample += count;
    chunk = nextChunkSamples(count, ms);
    if (progress) progress(double(sample) / settings.samplesPerPixel, passName(Pass::TracePaths));
  }

  RenderOutput out;
  out.image = resolveImage(ctx, pipelines, runner, accumulation, nullptr, 0.0f, width, height);
  out.passes = runner.timings();
  out.samplesPerPixel = settings.samplesPerPixel;
  out.nonFiniteSamples = counters.totals().nonFiniteSamples;
  out.negativeSamples = counters.totals().negativeSamples;
  out.raysTraced = counters.totals().rays;
  out.counters = countersJson(counters.totals());
  out.wallMs = millisecondsSince(start);
  return out;
}

}  // namespace manylight
