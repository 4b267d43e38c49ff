// The scene on the device: BVH, triangles, vertices, materials, textures and lights in storage buffers,
// and a SceneData block holding their addresses (the one pointer every pass receives).
#pragma once
#include "gpu/buffers.h"
#include "scene/bvh.h"
#include "scene/emitter_tree.h"
#include "gpu/texel_buffer_set.h"
#include "gpu/programs.h"
#include "scene/scene.h"
#include "scene/scene_features.h"

namespace manylight {

struct SceneSummary {
  size_t triangles = 0;
  size_t vertices = 0;
  size_t materials = 0;
  size_t textures = 0;
  size_t emissiveTriangles = 0;
  size_t punctualLights = 0;
  size_t bvhNodes = 0;
  uint32_t bvhDepth = 0;
  double bvhBuildMs = 0;
  uint32_t emitterTreeDepth = 0;  // 0 without finite lights
  double emitterTreeBuildMs = 0;
  double surfaceArea = 0;  // one side of every triangle, world units^2
  std::string environment;  // describeEnvironment, or empty for none
};

struct GpuScene {
  Buffer nodes, triangles, shading, vertices, materials, textures, texels, lights, sceneData;
  Buffer environmentTexels, environmentRowCdf, environmentColumnCdf, environmentMap;  // empty without one
  Buffer emitterTree, emitterTrails;  // empty without finite lights
  // nodes, triangles, shading, vertices, materials and lights again as texel buffers (kSceneTexelFormats),
  // in the descriptor set every pass that traces rays or shades binds (dispatch's sets.scene).
  TexelBufferSet sceneTexels;
  gpu::SceneData data{};
  SceneSummary summary;
  SceneCamera camera;                           // the scene's camera; the aspect comes with each render
  Bvh bvh;                                      // kept for host-side queries (tests)
  std::vector<gpu::TriangleGeometry> ordered;   // triangles in BVH order
  SceneFeatures features;                       // analyseScene of the scene uploaded
  // The SPEC_SCENE_FEATURES the pipelines are specialised with: sceneFeatureBits(features), or every
  // feature for the general pipelines (--shader-variants general).
  uint32_t shaderFeatures = gpu::SCENE_FEATURES_ALL;
};

// Everything uploadScene puts on the device, built on the host (BVH, BVH-ordered triangles and shading,
// the light list, packed textures): all the work a scene file can steer, without a device (the fuzzer).
struct HostSceneData {
  Bvh bvh;
  double bvhBuildMs = 0;
  std::vector<gpu::TriangleGeometry> ordered;
  std::vector<gpu::TriangleShading> shading;
  std::vector<gpu::Light> lights;
  EmitterTree emitterTree;
  double emitterTreeBuildMs = 0;
  std::vector<gpu::TextureInfo> textureInfos;
  std::vector<uint32_t> texels;
};
HostSceneData prepareSceneData(const Scene& scene);

// Specialization constants that compile out the features this scene does not use (shaderFeatures).
std::vector<SpecConstant> sceneFeatureConstants(const GpuScene& gpuScene);
// Pipelines specialised to the scene's features (the default) or general ones (every feature compiled in).
void specialiseShaders(GpuScene& gpuScene, bool specialise);

GpuScene uploadScene(VulkanContext& ctx, const Scene& scene);
void setCamera(VulkanContext& ctx, GpuScene& gpuScene, const gpu::Camera& camera);
// The scene's own camera on a film (a window of its frame, or the whole of it).
void setFilm(VulkanContext& ctx, GpuScene& gpuScene, const Film& film);
// ... on the whole frame of a width x height image.
void setImageSize(VulkanContext& ctx, GpuScene& gpuScene, uint32_t width, uint32_t height);
// Releases its buffers now (they are also released with it): tests that measure device memory need it.
void destroyGpuScene(VulkanContext& ctx, GpuScene& gpuScene);

}  // namespace manylight
