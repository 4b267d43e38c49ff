#include "render/auto/pilot.h"
#include "gpu/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/gtc/packing.hpp>

#include "render/many_light/light_set.h"
#include "render/many_light/pipeline.h"
#include "render/many_light/primary_hits.h"
#include "render/many_light/stage_context.h"
#include "render/progressive.h"
#include "render/pt/path_tracer.h"
#include "scene/scene_features.h"

namespace manylight {

bool glossyLobe(float metallic, float specular, glm::vec2 alpha) {
  const float glossyAlpha = kGlossyRoughness * kGlossyRoughness;
  return (metallic > 0 || specular > 0) && std::min(alpha.x, alpha.y) <= glossyAlpha;
}

namespace {

// The pilot's passes count toward its time (the render's first pass, auto_pilot).
void addTiming(PilotFacts& pilot, const std::vector<PassTiming>& passes) {
  for (const PassTiming& p : passes) {
    pilot.gpuMs += p.gpuMs;
    pilot.submissions += p.submissions;
  }
}

// The record's lobe as packLight (light_record.glsl) wrote it.
bool glossyRecord(const gpu::LightRecord& r) {
  const float metallic = glm::unpackUnorm2x16(r.baseColorBMetallic).y;
  const float specular = glm::unpackHalf2x16(r.specularColorBSpecular).y;
  return glossyLobe(metallic, specular, glm::unpackHalf2x16(r.alpha));
}


// Of the pixels whose camera ray hits the scene: those on a glossy lobe.
double glossyPixelShare(StageContext& stage, glm::uvec2 size, uint32_t seed) {
  setImageSize(stage.ctx, stage.scene, size.x, size.y);
  PrimaryHits primary(stage, size.x, size.y, 1);
  Buffer direct = createBuffer(stage.ctx, sizeof(glm::vec4) * primary.pixels(), "pilot direct light");
  stage.runner.recordSetup([&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, direct.buffer, 0, VK_WHOLE_SIZE, 0); });
  primary.trace(0, seed, {seed, 0}, 1, direct.address);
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

double timeLeftAfterPilotMs(double seconds, const PilotFacts& pilot) {
  return std::max(1.0, seconds * 1000 - pilot.wallMs);
}

glm::uvec2 pilotImageSize(uint32_t width, uint32_t height) {
  const double scale = std::min(1.0, double(kPilotImageSide) / std::max(width, height));
  return {std::max(1u, uint32_t(std::lround(scale * width))), std::max(1u, uint32_t(std::lround(scale * height)))};
}

LightPathFacts measureTransport(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights,
                                uint32_t width, uint32_t height, uint32_t seed, PilotFacts& timing) {
  const auto start = std::chrono::steady_clock::now();
  PassRunner runner(ctx);
  CounterBuffer counters(ctx, runner);
  StageContext stage{ctx, pipelines, scene, runner, counters};
  LightSetConfig settings;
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
  addTiming(timing, runner.timings());
  timing.wallMs += millisecondsSince(start);
  return facts;
}

PathTracerFacts measurePathTracer(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t width,
                                  uint32_t height, uint32_t seed, LightSampler lightSampler, PilotFacts& timing) {
  const auto start = std::chrono::steady_clock::now();
  const glm::uvec2 size = pilotImageSize(width, height);
  PathTracerPlan settings;
  settings.width = size.x;
  settings.height = size.y;
  settings.samplesPerPixel = kPathTracerPilotSpp;
  settings.seed = seed;
  chooseLightSampler(settings, lightSampler, scene.features);
  RenderOutput a = renderPathTraced(ctx, pipelines, scene, settings);
  settings.seed = iterationSeed(seed, 1);  // an independent image, as a progressive render's second
  RenderOutput b = renderPathTraced(ctx, pipelines, scene, settings);
  addTiming(timing, a.passes);
  addTiming(timing, b.passes);
  timing.wallMs += millisecondsSince(start);
  PathTracerFacts facts;
  facts.images[0] = std::move(a.image);
  facts.images[1] = std::move(b.image);
  facts.relMsePerSample = oneRenderRelMse(facts.images[0], facts.images[1]) * kPathTracerPilotSpp;
  facts.msPerPixelSample = (passMilliseconds(a.passes, Pass::TracePaths) + passMilliseconds(b.passes, Pass::TracePaths)) /
                           (2.0 * size.x * size.y * kPathTracerPilotSpp);
  return facts;
}

namespace {

// Passes whose work is per pixel sample; the rest (light paths, shadow maps, rows) is per light.
bool perPixelPass(const std::string& name) {
  for (Pass p : {Pass::TracePrimary, Pass::TraceCompensation, Pass::GatherVpls, Pass::GatherCompensation,
                 Pass::GatherNear, Pass::ResolveImage, Pass::TracePaths})
    if (name == passName(p)) return true;
  return false;
}

}  // namespace

CandidatePilot measureCandidate(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                                const RenderSettings& settings, PilotFacts& timing) {
  const auto start = std::chrono::steady_clock::now();
  const glm::uvec2 size = pilotImageSize(settings.frame.width, settings.frame.height);
  const double pixelScale = double(settings.frame.width) * settings.frame.height / (double(size.x) * size.y);
  CandidatePilot pilot;
  for (uint32_t i = 0; i < kCandidatePilotRenders; ++i) {
    FrameSettings frame = settings.frame;
    frame.width = size.x;
    frame.height = size.y;
    frame.seed = iterationSeed(settings.frame.seed, i);  // independent light sets and pixel samples
    ManyLightSettings manyLight = settings.manyLight;
    manyLight.rowColumn.choiceSeed = iterationSeed(manyLight.rowColumn.choiceSeed, i);
    GroupsRead read;
    RenderOutput out =
        renderManyLight(ctx, pipelines, scene, planManyLight(frame, SettingsView(manyLight, read), scene.features));
    addTiming(timing, out.passes);
    for (const PassTiming& p : out.passes) pilot.renderMs += p.gpuMs * (perPixelPass(p.name) ? pixelScale : 1.0) / kCandidatePilotRenders;
    pilot.renders.push_back(std::move(out.image));
  }
  for (uint32_t half = 0; half < 2; ++half) {
    const Image& first = pilot.renders[half];
    pilot.images[half] = blackImage(first.width, first.height);
    for (size_t i = half; i < pilot.renders.size(); i += 2)
      addScaled(pilot.images[half], pilot.renders[i], 2.0 / pilot.renders.size());
  }
  timing.wallMs += millisecondsSince(start);
  return pilot;
}

namespace {

// A pilot's many-light render: `lights` point lights with maps of `mapSize`, clamped at c (+inf: off),
// seen through `visibility`, over the pilot image.
RenderOutput pilotManyLightRender(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, glm::uvec2 size,
                                  uint32_t seed, uint32_t lights, uint32_t mapSize, float c, VplVisibility visibility) {
  FrameSettings frame;
  frame.width = size.x;
  frame.height = size.y;
  frame.seed = seed;
  ManyLightSettings settings;
  settings.lights.count = lights;
  settings.shadowMaps.size = mapSize;
  settings.clamp.clamp = std::isinf(c) ? Clamp{ClampMode::Off} : Clamp{ClampMode::Fixed, c};
  settings.visibility.mode = visibility;
  GroupsRead read;
  return renderManyLight(ctx, pipelines, scene, planManyLight(frame, SettingsView(settings, read), scene.features));
}

}  // namespace

void measureVirtualLights(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights, float c,
                          uint32_t mapSize, uint32_t width, uint32_t height, uint32_t seed, PilotFacts& pilot) {
  const auto start = std::chrono::steady_clock::now();
  const glm::uvec2 size = pilotImageSize(width, height);
  RenderOutput clamped = pilotManyLightRender(ctx, pipelines, scene, size, seed, std::min(lights, kClampPilotLights),
                                              kClampPilotMapSize, c, VplVisibility::ShadowMap);
  addTiming(pilot, clamped.passes);
  // Of the image with clamping's loss added back: the share of the unclamped energy that was removed.
  const double removedOfClamped = clamped.methodStats.value("energy_removed_relative", 0.0);
  pilot.clamp = c;
  pilot.clampRemovedShare = removedOfClamped / (1 + removedOfClamped);
  const double vpls = std::max(1.0, clamped.methodStats.value("vpl_count", 1.0)), pixels = double(size.x) * size.y;
  pilot.cost.mapMsPerLightTexel =
      passMilliseconds(clamped.passes, Pass::RenderShadowMaps) / (vpls * kClampPilotMapSize * kClampPilotMapSize);
  pilot.cost.gatherMsPerPair = passMilliseconds(clamped.passes, Pass::GatherVpls) / (vpls * pixels);
  pilot.cost.primaryMsPerPixel = passMilliseconds(clamped.passes, Pass::TracePrimary) / pixels;

  // Shadow maps of the render's size against shadow rays, pair by pair.
  RenderOutput compared = pilotManyLightRender(ctx, pipelines, scene, size, seed, std::min(lights, kVisibilityPilotLights),
                                               mapSize, INFINITY, VplVisibility::Compare);
  addTiming(pilot, compared.passes);
  const double energy = sumRgb(compared.image.pixels);
  const double moved = std::abs(compared.methodStats.value("visibility_energy_moved", 0.0));
  pilot.shadowMapErrorShare = energy > 0 ? std::min(1.0, moved / energy) : 0.0;
  pilot.wallMs += millisecondsSince(start);
}

}  // namespace manylight
