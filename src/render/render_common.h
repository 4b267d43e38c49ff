// What every method's host loop shares: the device's RenderCounters drained into 64-bit totals,
// bounded pixel ranges, and the resolve into the output image.
#pragma once
#include "buffers.h"
#include "image.h"
#include "pass_runner.h"
#include "programs.h"
#include "render_types.h"
#include "scene_types.h"

namespace manylight {

struct CounterTotals {
  uint64_t nonFinite = 0;
  uint64_t negative = 0;
  uint64_t rays = 0;
  uint64_t vpls = 0;
  uint64_t pairsContributing = 0;
  uint64_t pairsClamped = 0;
  uint64_t visibilityCompared = 0;
  uint64_t visibilityMismatches = 0;
  double visibilityAbsDifference = 0;
  double visibilityEnergyDifference = 0;
  double visibilityRayEnergy = 0;
  uint64_t compensationPaths = 0;
  uint64_t compensationFirstSegmentEnds = 0;
  uint64_t compensationSegments = 0;
};

// Adds the device counters to `totals`, zeroes them on the device, and returns what they held.
gpu::RenderCounters drainCounters(VulkanContext& ctx, Buffer& counters, CounterTotals& totals);

// Pixels per dispatch, so the group count stays far below maxComputeWorkGroupCount[0] (65535 x 64).
constexpr uint32_t kMaxPixelsPerDispatch = 1u << 20;

// Calls fn(first, count) for consecutive ranges of at most kMaxPixelsPerDispatch pixels.
template <class Fn>
void forEachPixelRange(uint32_t pixelCount, Fn&& fn) {
  for (uint32_t first = 0; first < pixelCount; first += kMaxPixelsPerDispatch)
    fn(first, std::min(kMaxPixelsPerDispatch, pixelCount - first));
}

// Runs the "resolve_image" pass: (accumulation + secondary * secondaryScale) / count per pixel, written
// over `accumulation` (its sums are gone afterwards), and reads the image back. `secondary` may be null.
Image resolveImage(VulkanContext& ctx, PipelineLibrary& pipelines, PassRunner& runner, Buffer& accumulation,
                   const Buffer* secondary, float secondaryScale, uint32_t width, uint32_t height);

}  // namespace manylight
