#include "render/many_light/visibility.h"

#include "render/passes.h"

#include <stdexcept>

namespace manylight {

ShadowMaps::ShadowMaps(StageContext& stage, uint32_t mapSize, ShadowMapRays rays)
    : stage_(stage), mapSize_(mapSize), rays_(rays),
      depths_(createBuffer(stage.ctx, sizeof(float) * kBatch * mapSize * mapSize, "shadow maps")),
      depthTexels_(stage.ctx, stage.ctx.shadowMapSetLayout, {{&depths_, VK_FORMAT_R32_SFLOAT}}) {}

void ShadowMaps::render(const gpu::LightSelection& selection) { record(selection, 0, 0); }

void ShadowMaps::renderAtPoints(VkDeviceAddress hits, VkDeviceAddress pointIndices, uint32_t first, uint32_t count) {
  gpu::LightSelection points{};
  points.entryOffset = first;
  points.entryCount = count;
  record(points, hits, pointIndices);
}

void ShadowMaps::record(const gpu::LightSelection& selection, VkDeviceAddress points, VkDeviceAddress pointIndices) {
  if (selection.entryCount > kBatch) throw std::logic_error("more shadow maps than a batch holds");
  const Pipeline& pipeline = stage_.pipelines.get(passShader(Pass::RenderShadowMaps), sceneFeatureConstants(stage_.scene));
  const uint32_t texels = mapSize_ * mapSize_;
  // Maps per dispatch so that one dispatch stays within kMaxPixelsPerDispatch texels; one workgroup of
  // kThreadsPerMap invocations renders a map (render_shadow_maps.comp).
  const uint32_t mapsPerDispatch = std::max(1u, kMaxPixelsPerDispatch / texels);
  stage_.runner.record(passName(Pass::RenderShadowMaps), uint64_t(selection.entryCount) * texels, [&](VkCommandBuffer cmd) {
    forEachSelectionPart(selection, mapsPerDispatch, [&](const gpu::LightSelection& part) {
      const VkDeviceAddress firstMap = VkDeviceAddress(part.entryOffset - selection.entryOffset) * texels;
      gpu::ShadowMapPush push{stage_.scene.sceneData.address, depths_.address + firstMap * sizeof(float),
                              stage_.counters.address(), points, pointIndices, part, mapSize_,
                              rays_ == ShadowMapRays::EveryTexelTraversed ? 1u : 0u};
      dispatch(cmd, pipeline, part.entryCount * kThreadsPerMap, push, stage_.scene.sceneTexels.set());
    });
  });
}

}  // namespace manylight
