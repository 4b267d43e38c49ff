#include "render/many_light/primary_hits.h"

#include "render/passes.h"

namespace manylight {

PrimaryHits::PrimaryHits(StageContext& stage, uint32_t width, uint32_t height, uint32_t samplesHeld,
                         bool throughNearMirrors)
    : stage_(stage), width_(width), height_(height), pixels_(width * height), throughNearMirrors_(throughNearMirrors),
      hits_(createBuffer(stage.ctx, sizeof(gpu::PrimaryHit) * pixels_ * samplesHeld, "primary hits")) {}

void PrimaryHits::trace(uint32_t sample, uint32_t seed, gpu::PixelSamples pixels, uint32_t directSamples,
                        VkDeviceAddress direct, std::optional<uint32_t> slot) {
  const Pipeline& pipeline = stage_.pipelines.get(passShader(Pass::TracePrimary), sceneFeatureConstants(stage_.scene));
  gpu::TracePrimaryPush push{};
  push.scene = stage_.scene.sceneData.address;
  push.hits = hits(slot.value_or(sample));
  push.direct = direct;
  push.counters = stage_.counters.address();
  push.sampleIndex = sample;
  push.seed = seed;
  push.directSamples = directSamples;
  push.pixelSamples = pixels;
  push.throughNearMirrors = throughNearMirrors_ ? 1u : 0u;
  push.directPart = gpu::TRACE_PRIMARY_DIRECT_PART;
  // The light samples in parts, a dispatch each (llvmpipe's loop budget); the first part also when
  // there are none (it traces the camera ray).
  for (uint32_t first = 0; first == 0 || first < directSamples; first += gpu::TRACE_PRIMARY_DIRECT_PART) {
    push.directFirst = first;
    push.directCount = std::min(gpu::TRACE_PRIMARY_DIRECT_PART, directSamples - std::min(directSamples, first));
    // Each pixel sample traces up to 1 + 2 x directCount rays at each of its hits, the mirrors'
    // included (counted work: the runner waits before the ray counter could wrap).
    const uint64_t rays = uint64_t(pixels_) * (1 + 2 * push.directCount) * (1 + gpu::MAX_MIRROR_BOUNCES);
    stage_.runner.record(passName(Pass::TracePrimary), rays, [&](VkCommandBuffer cmd) {
      forEachPixelRange(pixels_, [&](uint32_t firstPixel, uint32_t count) {
        push.pixelOffset = firstPixel;
        push.pixelCount = count;
        dispatch(cmd, pipeline, count, push, stage_.scene.sceneTexels.set());
      });
    });
  }
}

}  // namespace manylight
