#include "render/pt/path_tracer.h"
#include "gpu/stopwatch.h"

#include <algorithm>
#include <chrono>

#include "shaders/pt/pt_types.h"
#include "render/render_common.h"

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

RenderOutput renderPathTraced(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                              const PathTracerSettings& settings, uint32_t width, uint32_t height,
                              const ProgressFn& progress) {
  auto start = std::chrono::steady_clock::now();
  const uint32_t pixelCount = width * height;
  setImageSize(ctx, scene, width, height);
  const Pipeline& trace = pipelines.get("trace_paths", sceneFeatureConstants(scene));

  Buffer accumulation = createBuffer(ctx, sizeof(glm::vec4) * pixelCount, "accumulation");
  PassRunner runner(ctx);
  CounterBuffer counters(ctx, runner);
  runner.recordSetup([&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, accumulation.buffer, 0, VK_WHOLE_SIZE, 0); });
  uint32_t chunk = 1;
  for (uint32_t sample = 0; sample < settings.samplesPerPixel;) {
    uint32_t count = std::min(chunk, settings.samplesPerPixel - sample);
    double ms = runner.run("trace_paths", [&](VkCommandBuffer cmd) {
      for (uint32_t s = sample; s < sample + count; ++s) {
        forEachPixelRange(pixelCount, [&](uint32_t first, uint32_t count) {
          gpu::PathTracePush push{};
          push.scene = scene.sceneData.address;
          push.accumulation = accumulation.address;
          push.counters = counters.address();
          push.imageSize = {width, height};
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
    if (progress) progress(double(sample) / settings.samplesPerPixel);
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
