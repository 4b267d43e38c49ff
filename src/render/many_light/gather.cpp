#include "render/many_light/gather.h"

#include "render/passes.h"

namespace manylight {
namespace {

uint32_t visibilityMode(VplVisibility v) {
  switch (v) {
    case VplVisibility::Ray: return gpu::VISIBILITY_RAY;
    case VplVisibility::Compare: return gpu::VISIBILITY_COMPARE;
    case VplVisibility::Hybrid: return gpu::VISIBILITY_HYBRID;
    default: return gpu::VISIBILITY_SHADOW_MAP;
  }
}

}  // namespace

void addLightModelConstants(const LightModelConfig& model, std::vector<SpecConstant>& constants) {
  constants.push_back({gpu::SPEC_VPL_EMISSION_DIFFUSE, model.diffuseEmission ? 1u : 0u});
  if (model.spherical) {
    constants.push_back({gpu::SPEC_SPHERICAL_LIGHTS, 1u});
    constants.push_back({gpu::SPEC_VSL_SAMPLES, model.vslSamples});
  }
}

LightGather::LightGather(StageContext& stage, const GatherConfig& settings) : stage_(stage), settings_(settings) {}

void LightGather::gather(const std::string& passName, const gpu::LightSelection& selection, const ShadowMaps* maps,
                         const GatherTarget& target) {
  std::vector<SpecConstant> constants = sceneFeatureConstants(stage_.scene);
  constants.push_back({gpu::SPEC_VISIBILITY_MODE, visibilityMode(settings_.visibility)});
  addLightModelConstants(settings_.model, constants);
  if (target.weightedReceivers) constants.push_back({gpu::SPEC_WEIGHTED_RECEIVERS, 1u});
  const Pipeline& pipeline = stage_.pipelines.get(passShader(Pass::GatherVpls), constants);
  forEachSelectionPart(selection, kLightsPerDispatch, [&](const gpu::LightSelection& part) {
    stage_.runner.record(passName, uint64_t(target.count) * part.entryCount, [&](VkCommandBuffer cmd) {
      forEachPixelRange(target.count, [&](uint32_t first, uint32_t count) {
        gpu::GatherPush push{};
        push.scene = stage_.scene.sceneData.address;
        push.depths = maps ? maps->depths() : 0;
        push.hits = target.receivers;
        push.indirect = target.indirect;
        push.removed = target.removed;
        push.counters = stage_.counters.address();
        push.lights = part;
        push.pixelOffset = first;
        push.pixelCount = count;
        push.depthBaseEntry = selection.entryOffset;
        push.mapSize = maps ? maps->mapSize() : 0;
        push.clampValue = settings_.clampValue;
        push.seed = settings_.model.seed;
        push.causticsApart = settings_.causticsApart && !target.weightedReceivers;
        push.nearRadius = target.nearRadius;
        dispatch(cmd, pipeline, count, push, {stage_.scene.sceneTexels.set(), maps ? maps->set() : VK_NULL_HANDLE});
        computeBarrier(cmd);  // the next dispatch adds to the same pixels
      });
    });
  });
}

}  // namespace manylight
