// What every method's host loop shares: the device's RenderCounters drained into 64-bit totals,
// bounded pixel ranges, and the resolve into the output image.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <type_traits>

#include "gpu/buffers.h"
#include "render/image.h"
#include "gpu/pass_runner.h"
#include "gpu/programs.h"
#include "shaders/lib/render_types.h"
#include "shaders/lib/scene_types.h"

namespace manylight {

// The render counters summed over a render: a field per counter of MANYLIGHT_RENDER_COUNTERS, 64-bit
// for the device's uints and double for its floats.
template <class T>
using CounterSum = std::conditional_t<std::is_floating_point_v<T>, double, uint64_t>;
#define MANYLIGHT_COUNTER_TOTAL(type, name, group) CounterSum<decltype(gpu::RenderCounters::name)> name = 0;
struct CounterTotals {
  MANYLIGHT_RENDER_COUNTERS(MANYLIGHT_COUNTER_TOTAL)
};
#undef MANYLIGHT_COUNTER_TOTAL

// {"render": {"non_finite_samples": ..., "rays": ...}, "vpl": {...}, ...}: every counter by its group,
// those of groups a render never touched (all zero) left out.
nlohmann::json countersJson(const CounterTotals& totals);

// A render's RenderCounters in host-visible memory. Shaders add to them with atomics; after every wait
// (the runner's after-wait hook) the host adds them into 64-bit totals and zeroes them, with no copy and
// no submission, so their 32 bits need only hold one batch's work.
class CounterBuffer {
 public:
  CounterBuffer(VulkanContext& ctx, PassRunner& runner);
  CounterBuffer(const CounterBuffer&) = delete;
  CounterBuffer& operator=(const CounterBuffer&) = delete;

  VkDeviceAddress address() const { return buffer_.address; }
  const CounterTotals& totals() const { return totals_; }

 private:
  void drain();
  Buffer buffer_;
  PassRunner& runner_;
  CounterTotals totals_;
};

// Pixels per dispatch, so the group count stays far below maxComputeWorkGroupCount[0] (65535 x 64).
constexpr uint32_t kMaxPixelsPerDispatch = 1u << 20;

// Calls fn(first, count) for consecutive ranges of at most kMaxPixelsPerDispatch pixels.
template <class Fn>
void forEachPixelRange(uint32_t pixelCount, Fn&& fn) {
  for (uint32_t first = 0; first < pixelCount; first += kMaxPixelsPerDispatch)
    fn(first, std::min(kMaxPixelsPerDispatch, pixelCount - first));
}

// The jitter points of a render's camera rays: a progressive iteration's, where progressive.h set them
// (the run's seed, after the points of the iterations before); else the render's own seed's from the
// first point, so that renders of other seeds (independent estimates) jitter independently.
inline gpu::PixelSamples renderPixelSamples(const std::optional<gpu::PixelSamples>& iteration, uint32_t seed) {
  return iteration.value_or(gpu::PixelSamples{seed, 0});
}

// Runs the "resolve_image" pass: accumulation / count + secondary * secondaryScale per pixel, written
// over `accumulation` (its sums are gone afterwards), and reads the image back. `secondary` may be null.
Image resolveImage(VulkanContext& ctx, PipelineLibrary& pipelines, PassRunner& runner, Buffer& accumulation,
                   const Buffer* secondary, float secondaryScale, uint32_t width, uint32_t height);

}  // namespace manylight
