#include "pilot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/gtc/packing.hpp>

#include "instant_radiosity.h"
#include "light_set.h"
#include "primary_hits.h"
#include "scene_features.h"
#include "stage_context.h"

namespace manylight {

bool glossyLobe(float metallic, float specular, glm::vec2 alpha) {
  const float glossyAlpha = kGlossyRoughness * kGlossyRoughness;
  return (metallic > 0 || specular > 0) && std::min(alpha.x, alpha.y) <= glossyAlpha;
}

namespace {

double elapsedMs(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The record's lobe as packLight (vpl.glsl) wrote it.
bool glossyRecord(const gpu::LightRecord& r) {
  const float metallic = glm::unpackUnorm2x16(r.baseColorBMetallic).y;
  const float specular = glm::unpackHalf2x16(r.specularColorBSpecular).y;
  return glossyLobe(metallic, specular, glm::unpackHalf2x16(r.alpha));
}

}  // namespace

glm::uvec2 pilotImageSize(uint32_t width, uint32_t height) {
  const double scale = std::min(1.0, double(kPilotImageSide) / std::max(width, height));
  return {std::max(1u, uint32_t(std::lround(scale * width))), std::max(1u, uint32_t(std::lround(scale * height)))};
}

namespace {

// Of the pixels whose camera ray hits the scene: those on a glossy lobe.
double glossyPixelShare(StageContext& stage, glm::uvec2 size, uint32_t seed) {
  setImageSize(stage.ctx, stage.scene, size.x, size.y);
  PrimaryHits primary(stage, size.x, size.y, 1);
  Buffer direct = createBuffer(stage.ctx, sizeof(glm::vec4) * primary.pixels(), "pilot direct light");
  stage.runner.recordSetup([&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, direct.buffer, 0, VK_WHOLE_SIZE, 0); });
  primary.trace(0, seed, 1, direct.address);
  stage.runner.flush();
  uint32_t hits = 0, glossy = 0;
  for (const gpu::PrimaryHit& hit : downloadAll<gpu::PrimaryHit>(stage.ctx, primary.buffer(), primary.pixels())) {
    if (!hit.valid) continue;
    hits++;
    glossy += glossyLobe(hit.surface.metallic, hit.surface.specular, hit.surface.alpha);
  }
  return hits ? double(glossy) / hits : 0.0;
}

}  // namespace

LightPathFacts measureTransport(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights,
                                uint32_t width, uint32_t height, uint32_t seed, PilotFacts& timing) {
  const auto start = std::chrono::steady_clock::now();
  PassRunner runner(ctx);
  CounterBuffer counters(ctx, runner);
  StageContext stage{ctx, pipelines, scene, runner, counters};
  LightSetSettings settings;
  settings.targetLights = lights;
  settings.seed = seed;
  settings.residency = LightResidency::Resident;
  LightSet set(stage, settings);
  set.generate([](const LightChunk&) {});
  runner.flush();

  double direct = 0, indirect = 0, glossy = 0, glossyIndirect = 0;
  LightPathFacts facts;
  for (const LightChunk& chunk : set.chunks())
    for (const gpu::LightRecord& r : set.download(chunk)) {
      const double flux = double(r.flux.x) + r.flux.y + r.flux.z;
      if (!std::isfinite(flux)) continue;  // generate_vpls counts those; they carry no usable light
      const bool afterBounce = r.key % LightSet::kMaxVplBounces > 0;
      const bool isGlossy = glossyRecord(r);
      (afterBounce ? indirect : direct) += flux;
      if (isGlossy) glossy += flux;
      if (isGlossy && afterBounce) glossyIndirect += flux;
      facts.vertices++;
    }
  facts.glossyIndirectShare = indirect > 0 ? glossyIndirect / indirect : 0;
  facts.glossyLitShare = direct + indirect > 0 ? glossy / (direct + indirect) : 0;
  facts.indirectToDirect = direct > 0 ? indirect / direct : 0;
  facts.glossyPixelShare = glossyPixelShare(stage, pilotImageSize(width, height), seed);
  for (const PassTiming& p : runner.timings()) {
    timing.gpuMs += p.gpuMs;
    timing.submissions += p.submissions;
  }
  timing.wallMs += elapsedMs(start);
  return facts;
}

double measureClampedShare(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights, float c,
                           uint32_t width, uint32_t height, uint32_t seed, PilotFacts& timing) {
  const auto start = std::chrono::steady_clock::now();
  const glm::uvec2 size = pilotImageSize(width, height);
  InstantRadiositySettings settings;
  // Clamping does not need sharp shadows: small maps make the pilot's visibility 4x cheaper than a render's.
  settings.targetVpls = std::min(lights, kClampPilotLights);
  settings.shadowMapSize = 16;
  settings.clampMode = ClampMode::Fixed;
  settings.clampValue = c;
  settings.seed = seed;
  RenderOutput out = renderInstantRadiosity(ctx, pipelines, scene, settings, size.x, size.y);
  for (const PassTiming& p : out.passes) {
    timing.gpuMs += p.gpuMs;
    timing.submissions += p.submissions;
  }
  timing.wallMs += elapsedMs(start);
  // Of the image with clamping's loss added back: the share of the unclamped energy that was removed.
  const double removedOfClamped = out.methodStats.value("energy_removed_relative", 0.0);
  return removedOfClamped / (1 + removedOfClamped);
}

}  // namespace manylight
