// The visibility stage: a hemi-octahedral depth map for each light of a selection (render_shadow_maps),
// at most kBatch at once. Device memory is the batch's maps, whatever the light count.
#pragma once
#include "render/many_light/stage_context.h"
#include "gpu/texel_buffer_set.h"
#include "shaders/many_light/vpl_types.h"

namespace manylight {

// How render_shadow_maps finds each texel's closest hit: from the short list of triangles its tile's cone
// of directions meets (the renderer's way), or by one ray through the BVH per texel (the tests' reference:
// both give the same maps).
enum class ShadowMapRays { TileLists, EveryTexelTraversed };

class ShadowMaps {
 public:
  static constexpr uint32_t kBatch = 256;  // maps that exist at once
  static constexpr uint32_t kThreadsPerMap = 64;  // render_shadow_maps.comp's workgroup: one a map

  ShadowMaps(StageContext& stage, uint32_t mapSize, ShadowMapRays rays = ShadowMapRays::TileLists);

  // Renders the maps of `selection`'s entries (at most kBatch of them): map k is entry entryOffset + k's.
  void render(const gpu::LightSelection& selection);
  // Renders maps at receiver points instead: map k at hits[pointIndices[first + k]], k < count <= kBatch
  // (row-column sampling's rows, whose visibility of every light each map gives).
  void renderAtPoints(VkDeviceAddress hits, VkDeviceAddress pointIndices, uint32_t first, uint32_t count);

  VkDeviceAddress depths() const { return depths_.address; }
  const Buffer& depthBuffer() const { return depths_; }  // map k's texel (x, y) at k * size² + y * size + x
  // The depths as a texel buffer (set 1 of the passes that look the maps up: shadow_maps.glsl's shadowDepths).
  VkDescriptorSet set() const { return depthTexels_.set(); }
  uint32_t mapSize() const { return mapSize_; }

 private:
  void record(const gpu::LightSelection& selection, VkDeviceAddress points, VkDeviceAddress pointIndices);
  StageContext& stage_;
  const uint32_t mapSize_;
  const ShadowMapRays rays_;
  Buffer depths_;
  TexelBufferSet depthTexels_;
};

// Calls fn(part) for consecutive parts of `selection` of at most `entries` entries each.
template <class Fn>
void forEachSelectionPart(const gpu::LightSelection& selection, uint32_t entries, Fn&& fn) {
  for (uint32_t first = 0; first < selection.entryCount; first += entries) {
    gpu::LightSelection part = selection;
    part.entryOffset = selection.entryOffset + first;
    part.entryCount = std::min(entries, selection.entryCount - first);
    fn(part);
  }
}

}  // namespace manylight
