#include "render_common.h"

namespace manylight {

gpu::RenderCounters drainCounters(VulkanContext& ctx, Buffer& counters, CounterTotals& totals) {
  gpu::RenderCounters c;
  downloadBytes(ctx, counters, &c, sizeof(c));
  totals.nonFinite += c.nonFiniteSamples;
  totals.negative += c.negativeSamples;
  totals.rays += c.rays;
  totals.vpls += c.vplCount;
  totals.pairsContributing += c.pairsContributing;
  totals.pairsClamped += c.pairsClamped;
  totals.visibilityCompared += c.visibilityCompared;
  totals.visibilityMismatches += c.visibilityMismatches;
  totals.visibilityAbsDifference += c.visibilityAbsDifference;
  totals.visibilityEnergyDifference += c.visibilityEnergyDifference;
  totals.visibilityRayEnergy += c.visibilityRayEnergy;
  totals.compensationPaths += c.compensationPaths;
  totals.compensationFirstSegmentEnds += c.compensationFirstSegmentEnds;
  totals.compensationSegments += c.compensationSegments;
  clearBuffer(ctx, counters);
  return c;
}

Image resolveImage(VulkanContext& ctx, PipelineLibrary& pipelines, PassRunner& runner, Buffer& accumulation,
                   const Buffer* secondary, float secondaryScale, uint32_t width, uint32_t height) {
  const uint32_t pixelCount = width * height;
  const Pipeline& resolve = pipelines.get("resolve_image");
  // In place: each invocation reads its pixel's sums and then writes its mean there, so a frame needs no
  // second buffer of its size (which, allocated after the render, could fail after all the work).
  runner.run("resolve_image", [&](VkCommandBuffer cmd) {
    forEachPixelRange(pixelCount, [&](uint32_t first, uint32_t count) {
      const VkDeviceAddress offset = VkDeviceAddress(first) * sizeof(glm::vec4);  // every buffer is a vec4 per pixel
      dispatch(cmd, resolve, count,
               gpu::ResolvePush{accumulation.address + offset, secondary ? secondary->address + offset : 0,
                                accumulation.address + offset, count, secondaryScale});
    });
  });
  Image out;
  out.width = width;
  out.height = height;
  out.pixels = downloadAll<glm::vec4>(ctx, accumulation, pixelCount);
  return out;
}

}  // namespace manylight
