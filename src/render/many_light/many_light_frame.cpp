#include "render/many_light/many_light_frame.h"

#include <algorithm>

namespace manylight {

ManyLightFrame::ManyLightFrame(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                               const ManyLightFrameConfig& settings)
    : film(settings.film), width(settings.film.width), height(settings.film.height), samplesPerPixel(settings.samplesPerPixel),
      samplesPerGroup(std::min(settings.samplesPerGroup, settings.samplesPerPixel)), runner(ctx),
      counters(ctx, runner), stage{ctx, pipelines, scene, runner, counters},
      primary(stage, width, height, samplesPerGroup, settings.throughNearMirrors), lights(stage, settings.lights),
      gather(stage, settings.gather), direct(createBuffer(ctx, sizeof(glm::vec4) * pixels(), "direct light")),
      indirect(createBuffer(ctx, sizeof(glm::vec4) * pixels(), "VPL light")),
      removed(createBuffer(ctx, sizeof(glm::vec4) * pixels(), "clamped-away light")), nearRadius(samplesPerGroup, 0.0f) {
  if (usesShadowMaps(settings.gather.visibility)) maps.emplace(stage, settings.shadowMapSize);
  // Recorded into the first batch: no submission of its own.
  runner.recordSetup([&](VkCommandBuffer cmd) {
    for (Buffer* b : {&direct, &indirect, &removed}) vkCmdFillBuffer(cmd, b->buffer, 0, VK_WHOLE_SIZE, 0);
  });
  setFilm(ctx, scene, film);
}

GatherTarget ManyLightFrame::pixelTarget(uint32_t slot) const {
  return GatherTarget{primary.hits(slot), pixels(), false, indirect.address, removed.address, nearRadius.at(slot)};
}

void ManyLightFrame::resolveInto(RenderOutput& out) {
  // The direct light's mean is over its own samples; the gathers' sum is over samplesPerPixel hits.
  out.image = resolveImage(stage.ctx, stage.pipelines, runner, direct, &indirect,
                           lights.fluxScale() / float(samplesPerPixel), width, height);
  out.passes = runner.timings();
  out.samplesPerPixel = samplesPerPixel;
  out.nonFiniteSamples = counters.totals().nonFiniteSamples;
  out.negativeSamples = counters.totals().negativeSamples;
  out.raysTraced = counters.totals().rays;
  out.counters = countersJson(counters.totals());
}

}  // namespace manylight
