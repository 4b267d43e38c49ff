// The primary-hits stage (trace_primary): one camera ray per pixel and sample, its first hit kept as
// the receiver of the gather stage (through near mirrors, where it follows them, the surface their
// reflection reaches: vpl_types.h's PrimaryHit), its emission and direct light (next-event estimation, as
// in the path tracer) added into the image's accumulation. Device memory: a 116-byte hit per pixel and
// sample held (a group of the pixel samples at a time: ManyLightPlan::samplesPerGroup).
#pragma once
#include <optional>

#include "render/many_light/stage_context.h"
#include "shaders/many_light/vpl_types.h"

namespace manylight {

class PrimaryHits {
 public:
  PrimaryHits(StageContext& stage, uint32_t width, uint32_t height, uint32_t samplesHeld,
              bool throughNearMirrors = true);

  // Traces sample `sample` of every pixel (its jitter point pixels.first + sample): hits into
  // hits(slot), slot < samplesHeld, by default hits(sample), direct light into `direct` (a vec4 per pixel, w = the pixel's
  // sample count).
  void trace(uint32_t sample, uint32_t seed, gpu::PixelSamples pixels, uint32_t directSamples, VkDeviceAddress direct,
             std::optional<uint32_t> slot = std::nullopt);

  VkDeviceAddress hits(uint32_t sample) const {
    return hits_.address + VkDeviceAddress(sample) * pixels_ * sizeof(gpu::PrimaryHit);
  }
  uint32_t pixels() const { return pixels_; }
  const Buffer& buffer() const { return hits_; }  // the held samples' hits, slot after slot

 private:
  StageContext& stage_;
  const uint32_t width_, height_, pixels_;
  const bool throughNearMirrors_;
  Buffer hits_;
};

}  // namespace manylight
