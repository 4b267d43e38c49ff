#include "render/many_light/caustics.h"

#include "render/passes.h"

#include "render/render_common.h"

namespace manylight {

std::string whyCausticsStayWithTheVpls(CausticMode mode, const SceneFeatures& scene) {
  if (mode == CausticMode::Vpls) return "--caustics vpls";
  if (scene.causticCasterTriangles == 0) return "no caustic casters";
  if (scene.lights() == 0) return "no lights";
  return "";
}

Caustics::Caustics(ManyLightFrame& frame, uint32_t seed, float directWeight)
    : frame_(frame), seed_(seed), directWeight_(directWeight),
      layer_(createBuffer(frame.stage.ctx, sizeof(glm::vec4) * frame.pixels(), "caustics")) {
  const SceneFeatures& f = frame.stage.scene.features;
  casterCenter_ = 0.5f * (f.casterBoundsMin + f.casterBoundsMax);
  // Outward by a relative margin and a sliver of the scene's scale: no caster vertex may round outside.
  casterRadius_ = 0.5f * glm::length(f.casterBoundsMax - f.casterBoundsMin) * 1.001f + 1e-6f * frame.stage.scene.data.scale;
  frame.runner.recordSetup([&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, layer_.buffer, 0, VK_WHOLE_SIZE, 0); });
}

void Caustics::trace(uint32_t sample) {
  StageContext& stage = frame_.stage;
  const Pipeline& pipeline = stage.pipelines.get(passShader(Pass::TraceCaustics), sceneFeatureConstants(stage.scene));
  const uint32_t particles = particlesPerSample();
  frame_.runner.record(passName(Pass::TraceCaustics), [&](VkCommandBuffer cmd) {
    forEachPixelRange(particles, [&](uint32_t first, uint32_t count) {
      gpu::CausticPush push{};
      push.scene = stage.scene.sceneData.address;
      push.direct = frame_.direct.address;
      push.layer = layer_.address;
      push.counters = frame_.counters.address();
      push.casterCenter = casterCenter_;
      push.casterRadius = casterRadius_;
      push.particleOffset = first;
      push.particleCount = count;
      push.sampleIndex = sample;
      push.seed = seed_;
      push.directScale = directWeight_ / float(particles);
      push.layerScale = 1.0f / float(particles);
      push.maxBounces = LightSet::kMaxVplBounces;
      push.rouletteDepth = LightSet::kRouletteDepth;
      dispatch(cmd, pipeline, count, push, stage.scene.sceneTexels.set());
      computeBarrier(cmd);
    });
  });
  samplesTraced_++;
}

void Caustics::addTo(RenderOutput& out) const {
  std::vector<glm::vec4> sums = downloadAll<glm::vec4>(frame_.stage.ctx, layer_, frame_.pixels());
  Image layer{frame_.width, frame_.height, std::vector<glm::vec4>(frame_.pixels())};
  for (uint32_t i = 0; i < frame_.pixels(); ++i)
    layer.pixels[i] = glm::vec4(glm::vec3(sums[i]) / float(std::max(samplesTraced_, 1u)), 1.0f);
  const double energy = sumRgb(layer.pixels), imageEnergy = sumRgb(out.image.pixels);
  out.layers["caustics"] = std::move(layer);
  const CounterTotals& c = frame_.counters.totals();
  out.methodStats["caustics"] = {
      {"light_traced", true},
      {"caster_triangles", frame_.stage.scene.features.causticCasterTriangles},
      {"particles", c.causticParticles},
      {"splats", c.causticSplats},
      {"energy_share", imageEnergy > 0 ? energy / imageEnergy : 0.0}};
}

void addCausticsNotTraced(RenderOutput& out, CausticMode mode, const SceneFeatures& scene) {
  std::string why = whyCausticsStayWithTheVpls(mode, scene);
  out.methodStats["caustics"] = {{"light_traced", false},
                                 {"why", why.empty() ? "left out (CausticMode::LeftOut)" : why}};
}

}  // namespace manylight
