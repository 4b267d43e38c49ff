#include "render/many_light/compensation.h"

#include "render/passes.h"

#include <algorithm>

namespace manylight {
namespace {

constexpr uint32_t kMaxReceivers = (128u << 20) / sizeof(gpu::Receiver);

uint32_t receiverCapacity(const ManyLightFrame& frame, uint32_t pathsPerHit) {
  uint64_t wanted = uint64_t(frame.pixels()) * frame.samplesPerGroup * pathsPerHit * Compensation::kReceiversPerPath;
  return uint32_t(std::min<uint64_t>(wanted, kMaxReceivers));
}

}  // namespace

Compensation::Compensation(ManyLightFrame& frame, uint32_t pathsPerHit, bool causticsApart, float clampValue,
                           uint32_t seed, float directWeight)
    : frame_(frame), pathsPerHit_(pathsPerHit), seed_(seed), causticsApart_(causticsApart), clampValue_(clampValue),
      directWeight_(directWeight),
      receiverCapacity_(receiverCapacity(frame, pathsPerHit)),
      receivers_(createBuffer(frame.stage.ctx, sizeof(gpu::Receiver) * receiverCapacity_, "compensation receivers")),
      direct_(createBuffer(frame.stage.ctx, sizeof(glm::vec4) * frame.pixels(), "compensation (direct part)")),
      vpl_(createBuffer(frame.stage.ctx, sizeof(glm::vec4) * frame.pixels(), "compensation (VPL part)")) {
  frame.runner.recordSetup([&](VkCommandBuffer cmd) {  // into the first batch: no submission of its own
    for (Buffer* b : {&direct_, &vpl_}) vkCmdFillBuffer(cmd, b->buffer, 0, VK_WHOLE_SIZE, 0);
  });
}

void Compensation::tracePaths(uint32_t sample, uint32_t slot) {
  StageContext& stage = frame_.stage;
  const Pipeline& pipeline = stage.pipelines.get(passShader(Pass::TraceCompensation), sceneFeatureConstants(stage.scene));
  // Each submission allocates receiver slots from zero, after those in use: wait for the count.
  frame_.runner.flush();
  const uint64_t receiversBefore = frame_.counters.totals().receiverCount;
  frame_.runner.record(passName(Pass::TraceCompensation), [&](VkCommandBuffer cmd) {
    forEachPixelRange(frame_.pixels(), [&](uint32_t first, uint32_t count) {
      gpu::CompensationPush push{};
      push.scene = stage.scene.sceneData.address;
      push.hits = frame_.primary.hits(slot);
      push.receivers = receivers_.address + VkDeviceAddress(receiversUsed_) * sizeof(gpu::Receiver);
      push.direct = frame_.direct.address;
      push.compensation = direct_.address;
      push.counters = frame_.counters.address();
      push.pixelOffset = first;
      push.pixelCount = count;
      push.sampleIndex = sample;
      push.seed = seed_;
      push.pathsPerHit = pathsPerHit_;
      push.capacity = receiverCapacity_ - receiversUsed_;
      push.clampValue = clampValue_;
      push.directWeight = directWeight_;
      push.causticsApart = causticsApart_;
      dispatch(cmd, pipeline, count, push, stage.scene.sceneTexels.set());
      computeBarrier(cmd);
    });
  });
  frame_.runner.flush();
  uint32_t written = uint32_t(frame_.counters.totals().receiverCount - receiversBefore);
  uint32_t kept = std::min(written, receiverCapacity_ - receiversUsed_);
  receiverOverflow_ += written - kept;
  receiversUsed_ += kept;
}

void Compensation::gatherReceivers(const gpu::LightSelection& batch) {
  // The term's own VPL light goes into both of its sums: the image's VPL light and the layer's.
  frame_.gather.gather(passName(Pass::GatherCompensation), batch, frame_.shadowMaps(),
                       GatherTarget{receivers_.address, receiversUsed_, true, frame_.indirect.address, vpl_.address});
}

Image Compensation::layer(float fluxScale) {
  VulkanContext& ctx = frame_.stage.ctx;
  const uint32_t pixels = frame_.pixels();
  auto counts = downloadAll<glm::vec4>(ctx, frame_.direct, pixels);
  auto part = downloadAll<glm::vec4>(ctx, direct_, pixels);
  auto vpl = downloadAll<glm::vec4>(ctx, vpl_, pixels);
  Image layer{frame_.width, frame_.height, std::vector<glm::vec4>(pixels)};
  for (uint32_t i = 0; i < pixels; ++i) {
    float count = std::max(counts[i].w, 1.0f);
    layer.pixels[i] = glm::vec4((glm::vec3(part[i]) + glm::vec3(vpl[i]) * fluxScale) / count, 1.0f);
  }
  return layer;
}

void Compensation::addTo(RenderOutput& out, Image layer) const {
  const double energy = sumRgb(layer.pixels), imageEnergy = sumRgb(out.image.pixels);
  out.layers["compensation"] = std::move(layer);
  const CounterTotals& c = frame_.counters.totals();
  const uint64_t paths = c.compensationPaths;
  out.methodStats["compensation"] = {
      {"paths", paths},
      {"paths_per_hit", pathsPerHit_},
      {"first_segment_end_fraction", paths ? double(c.compensationFirstSegmentEnds) / paths : 0.0},
      {"receiver_pairs_contributing", c.receiverPairsContributing},
      {"receiver_pairs_clamped_fraction",
       c.receiverPairsContributing ? double(c.receiverPairsClamped) / c.receiverPairsContributing : 0.0},
      {"mean_segments_per_path", paths ? double(c.compensationSegments) / paths : 0.0},
      {"receivers", receiversUsed_},
      {"receiver_overflow", receiverOverflow_},
      {"energy_share", imageEnergy > 0 ? energy / imageEnergy : 0.0}};
}

}  // namespace manylight
