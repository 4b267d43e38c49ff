#include "path_tracer.h"

#include <algorithm>
#include <chrono>

namespace manylight {
namespace {

// A submission should take about this long: short enough that none runs for long (GPU watchdogs, a
// responsive progress bar), long enough that submit-and-wait overhead stays small.
constexpr double kTargetSubmissionMs = 150.0;
constexpr uint32_t kMaxSamplesPerSubmission = 256;
// Pixels per dispatch, so the group count stays far below maxComputeWorkGroupCount[0] (65535 x 64).
constexpr uint32_t kMaxPixelsPerDispatch = 1u << 20;

struct CounterTotals {
  uint64_t nonFinite = 0, negative = 0, rays = 0;
};

// Adds the device counters to the totals and zeroes them (the ray count is 32-bit on the device).
void drainCounters(VulkanContext& ctx, Buffer& counters, CounterTotals& totals) {
  gpu::RenderCounters c;
  downloadBytes(ctx, counters, &c, sizeof(c));
  totals.nonFinite += c.nonFiniteSamples;
  totals.negative += c.negativeSamples;
  totals.rays += c.raysLow;
  clearBuffer(ctx, counters);
}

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
  const Pipeline& resolve = pipelines.get("resolve_image");

  Buffer accumulation = createBuffer(ctx, sizeof(glm::vec4) * pixelCount, "accumulation");
  Buffer image = createBuffer(ctx, sizeof(glm::vec4) * pixelCount, "image");
  Buffer counters = createBuffer(ctx, sizeof(gpu::RenderCounters), "render counters");
  clearBuffer(ctx, accumulation);
  clearBuffer(ctx, counters);

  PassRunner runner(ctx);
  CounterTotals totals;
  uint32_t chunk = 1;
  for (uint32_t sample = 0; sample < settings.samplesPerPixel;) {
    uint32_t count = std::min(chunk, settings.samplesPerPixel - sample);
    double ms = runner.run("trace_paths", [&](VkCommandBuffer cmd) {
      for (uint32_t s = sample; s < sample + count; ++s) {
        for (uint32_t first = 0; first < pixelCount; first += kMaxPixelsPerDispatch) {
          gpu::PathTracePush push{};
          push.scene = scene.sceneData.address;
          push.accumulation = accumulation.address;
          push.counters = counters.address;
          push.imageSize = {width, height};
          push.pixelOffset = first;
          push.pixelCount = std::min(kMaxPixelsPerDispatch, pixelCount - first);
          push.sampleIndex = s;
          push.seed = settings.seed;
          push.maxDepth = settings.maxDepth;
          push.rouletteDepth = settings.rouletteDepth;
          dispatch(cmd, trace, push.pixelCount, push);
        }
        computeBarrier(cmd);  // sample s + 1 adds to the same accumulation texels
      }
    });
    drainCounters(ctx, counters, totals);
    sample += count;
    chunk = nextChunkSamples(count, ms);
    if (progress) progress(double(sample) / settings.samplesPerPixel);
  }

  runner.run("resolve_image", [&](VkCommandBuffer cmd) {
    dispatch(cmd, resolve, pixelCount, gpu::ResolvePush{accumulation.address, image.address, pixelCount, 0});
  });

  RenderOutput out;
  out.image.width = width;
  out.image.height = height;
  out.image.pixels = downloadAll<glm::vec4>(ctx, image, pixelCount);
  out.passes = runner.timings();
  out.samplesPerPixel = settings.samplesPerPixel;
  out.nonFiniteSamples = totals.nonFinite;
  out.negativeSamples = totals.negative;
  out.raysTraced = totals.rays;
  for (Buffer* b : {&accumulation, &image, &counters}) destroyBuffer(ctx, *b);
  out.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace manylight
