#include "scene/gpu_scene.h"
#include "gpu/stopwatch.h"

#include <chrono>

#include "scene/scene_features.h"
#include "scene/scene_lights.h"
#include "gpu/vk_check.h"

namespace manylight {

HostSceneData prepareSceneData(const Scene& scene) {
  HostSceneData h;
  std::vector<gpu::TriangleGeometry> geometry;
  geometry.reserve(scene.triangles.size());
  for (glm::uvec3 t : scene.triangles)
    geometry.push_back(makeTriangleGeometry(scene.vertices[t.x].position, scene.vertices[t.y].position,
                                            scene.vertices[t.z].position));
  auto start = std::chrono::steady_clock::now();
  h.bvh = buildBvh(geometry);
  h.bvhBuildMs = millisecondsSince(start);
  h.ordered = reorderTriangles(h.bvh, geometry);
  for (size_t i = 0; i < h.ordered.size(); ++i)
    if (isAlphaTested(scene.materials[scene.triangleMaterials[h.bvh.triangleOrder[i]]]))
      h.ordered[i].flags |= gpu::TRIANGLE_ALPHA_TESTED;

  h.shading.reserve(scene.triangles.size());
  for (uint32_t t : h.bvh.triangleOrder) h.shading.push_back({scene.triangles[t], scene.triangleMaterials[t], gpu::NO_LIGHT});
  h.lights = buildLightList(scene, h.ordered, h.shading);
  start = std::chrono::steady_clock::now();
  h.emitterTree = buildEmitterTree(h.lights, h.ordered, h.shading, scene.materials);
  h.emitterTreeBuildMs = millisecondsSince(start);

  std::vector<uint32_t> imageOffsets;
  for (const SceneTexture& t : scene.textures) {
    imageOffsets.push_back(uint32_t(h.texels.size()));
    h.texels.insert(h.texels.end(), t.texels.begin(), t.texels.end());
  }
  for (const TextureView& v : scene.textureViews) {
    const SceneTexture& image = scene.textures[v.image];
    h.textureInfos.push_back({imageOffsets[v.image], image.width, image.height, v.sampling, v.transformRow0, v.transformRow1, {}});
  }
  return h;
}

namespace {

// Refuses, before the BVH build (seconds for millions of triangles), a scene whose buffers of known size
// cannot fit the device: each within the largest buffer, together within the heap.
void checkSceneFitsDevice(const VulkanContext& ctx, const Scene& scene) {
  size_t texels = 0;
  for (const SceneTexture& t : scene.textures) texels += t.texels.size();
  const std::pair<const char*, uint64_t> buffers[] = {
      {"triangles", uint64_t(scene.triangles.size()) * sizeof(gpu::TriangleGeometry)},
      {"triangle shading", uint64_t(scene.triangles.size()) * sizeof(gpu::TriangleShading)},
      {"vertices", uint64_t(scene.vertices.size()) * sizeof(gpu::Vertex)},
      {"texels", uint64_t(texels) * sizeof(uint32_t)}};
  // The texel buffers of set 0 (kSceneTexelFormats): five words a triangle (its shading) is the most a
  // triangle takes (three texels of geometry, at most two texels of BVH nodes).
  const std::pair<const char*, uint64_t> texelViews[] = {
      {"triangle shading", 5 * uint64_t(scene.triangles.size())},
      {"vertices", 4 * uint64_t(scene.vertices.size())},
      {"materials", 8 * uint64_t(scene.materials.size())}};
  for (auto [name, texels] : texelViews)
    if (texels > ctx.info.maxTexelBufferElements)
      throw DeviceCapacityError(scene.path + ": the " + name + " of " + std::to_string(scene.triangles.size()) +
                                " triangles and " + std::to_string(scene.vertices.size()) + " vertices need " +
                                std::to_string(texels) + " texels, more than the " +
                                std::to_string(ctx.info.maxTexelBufferElements) + " of a texel buffer on " +
                                ctx.info.name + ": the scene is too big for this device");
  if (scene.triangles.size() >= kMaxBvhTriangles)
    throw DeviceCapacityError(scene.path + ": " + std::to_string(scene.triangles.size()) +
                              " triangles, more than the BVH addresses (" + std::to_string(kMaxBvhTriangles - 1) + ")");
  uint64_t total = 0;
  for (auto [name, bytes] : buffers) {
    total += bytes;
    requireBufferFits(ctx, scene.path + ": '" + name + "'", bytes);
  }
  if (ctx.info.deviceLocalHeapBytes && ctx.memory.current + total > ctx.info.deviceLocalHeapBytes)
    throw DeviceCapacityError(scene.path + ": " + std::to_string(scene.triangles.size()) + " triangles and " +
                              std::to_string(scene.vertices.size()) + " vertices need " + mib(total) +
                              " before their BVH, more than the " + mib(ctx.info.deviceLocalHeapBytes) +
                              " device-local heap of " + ctx.info.name + ": the scene is too big for this device");
}

// The environment's map and its sampling tables; SceneData.environment addresses them.
void uploadEnvironment(VulkanContext& ctx, const Environment& env, GpuScene& g) {
  g.environmentTexels = createBufferWith<glm::vec4>(ctx, env.texels, "environment texels");
  g.environmentRowCdf = createBufferWith<float>(ctx, env.rowCdf, "environment row cdf");
  g.environmentColumnCdf = createBufferWith<float>(ctx, env.columnCdf, "environment column cdf");
  gpu::EnvironmentMap map{};
  map.texels = g.environmentTexels.address;
  map.rowCdf = g.environmentRowCdf.address;
  map.columnCdf = g.environmentColumnCdf.address;
  map.width = env.width;
  map.height = env.height;
  map.rotationCos = std::cos(env.rotationRadians);
  map.rotationSin = std::sin(env.rotationRadians);
  g.environmentMap = createBufferWith<gpu::EnvironmentMap>(ctx, std::vector<gpu::EnvironmentMap>{map}, "environment map");
  g.data.environment = g.environmentMap.address;
}

}  // namespace

GpuScene uploadScene(VulkanContext& ctx, const Scene& scene) {
  checkSceneFitsDevice(ctx, scene);
  GpuScene g;
  HostSceneData h = prepareSceneData(scene);
  g.summary.bvhBuildMs = h.bvhBuildMs;
  g.summary.emitterTreeBuildMs = h.emitterTreeBuildMs;
  g.summary.emitterTreeDepth = h.emitterTree.depth;
  // A buffer that does not fit throws; those before it are released with `g`.
  g.nodes = createBufferWith<gpu::BvhNode>(ctx, h.bvh.nodes, "bvh nodes");
  g.triangles = createBufferWith<gpu::TriangleGeometry>(ctx, h.ordered, "triangles");
  g.shading = createBufferWith<gpu::TriangleShading>(ctx, h.shading, "triangle shading");
  g.vertices = createBufferWith<gpu::Vertex>(ctx, scene.vertices, "vertices");
  g.materials = createBufferWith<gpu::Material>(ctx, scene.materials, "materials");
  g.textures = createBufferWith<gpu::TextureInfo>(ctx, h.textureInfos, "texture infos");
  g.texels = createBufferWith<uint32_t>(ctx, h.texels, "texels");
  g.lights = createBufferWith<gpu::Light>(ctx, h.lights, "lights");
  if (!h.emitterTree.nodes.empty()) {
    g.emitterTree = createBufferWith<gpu::EmitterTreeNode>(ctx, h.emitterTree.nodes, "emitter tree");
    g.emitterTrails = createBufferWith<glm::uvec2>(ctx, h.emitterTree.trails, "emitter trails");
  }
  g.sceneData = createBuffer(ctx, sizeof(gpu::SceneData), "scene data");
  g.bvh = std::move(h.bvh);
  // Set 0 of every pipeline: the buffers the shaders read the most, as texels (kSceneTexelFormats).
  const Buffer* viewed[kSceneTexelBuffers] = {&g.nodes, &g.triangles, &g.shading, &g.vertices, &g.materials, &g.lights};
  std::vector<TexelBufferSet::View> views;
  for (uint32_t i = 0; i < kSceneTexelBuffers; ++i) views.push_back({viewed[i], kSceneTexelFormats[i]});
  g.sceneTexels = TexelBufferSet(ctx, ctx.sceneSetLayout, views);
  g.ordered = std::move(h.ordered);
  const std::vector<gpu::Light>& lights = h.lights;

  g.data.textures = g.textures.address;
  g.data.texels = g.texels.address;
  g.data.lightCount = uint32_t(lights.size());
  g.data.triangleCount = uint32_t(scene.triangles.size());
  g.data.boundsMin = scene.boundsMin;
  g.data.boundsMax = scene.boundsMax;
  g.data.scale = sceneLengthScale(scene.boundsMin, scene.boundsMax);
  g.data.environmentLight = gpu::NO_LIGHT;
  for (uint32_t i = 0; i < lights.size(); ++i)
    if (lights[i].type == gpu::LIGHT_ENVIRONMENT) g.data.environmentLight = i;
  g.data.emitterTree = g.emitterTree.address;
  g.data.emitterTrails = g.emitterTrails.address;
  for (const gpu::Light& l : lights)
    if (isFiniteLight(l)) g.data.finiteLightShare = l.cdf;  // they come first: the last one's cdf
  if (scene.environment) uploadEnvironment(ctx, *scene.environment, g);
  g.camera = scene.camera;
  setCamera(ctx, g, makeCamera(scene.camera, Film::whole(1, 1)));

  g.summary.triangles = scene.triangles.size();
  g.summary.vertices = scene.vertices.size();
  g.summary.materials = scene.materials.size();
  g.summary.textures = scene.textures.size();
  g.summary.punctualLights = scene.punctualLights.size();
  if (scene.environment) g.summary.environment = describeEnvironment(*scene.environment);
  for (auto& l : lights) g.summary.emissiveTriangles += l.type == gpu::LIGHT_TRIANGLE;
  for (const auto& t : g.ordered) g.summary.surfaceArea += 0.5 * glm::length(glm::cross(t.edge1, t.edge2));
  g.summary.bvhNodes = g.bvh.nodes.size();
  g.summary.bvhDepth = g.bvh.depth;
  g.features = analyseScene(scene);
  specialiseShaders(g, true);
  return g;
}

std::vector<SpecConstant> sceneFeatureConstants(const GpuScene& g) {
  return {{gpu::SPEC_SCENE_FEATURES, g.shaderFeatures}};
}

void specialiseShaders(GpuScene& g, bool specialise) {
  g.shaderFeatures = specialise ? sceneFeatureBits(g.features) : gpu::SCENE_FEATURES_ALL;
}

void setCamera(VulkanContext& ctx, GpuScene& g, const gpu::Camera& camera) {
  g.data.camera = camera;
  uploadBytes(ctx, g.sceneData, &g.data, sizeof(g.data));
}

void setFilm(VulkanContext& ctx, GpuScene& g, const Film& film) {
  setCamera(ctx, g, makeCamera(g.camera, film));
}

void setImageSize(VulkanContext& ctx, GpuScene& g, uint32_t width, uint32_t height) {
  setFilm(ctx, g, Film::whole(width, height));
}

void destroyGpuScene(VulkanContext&, GpuScene& g) {
  g.sceneTexels.reset();
  for (Buffer* b : {&g.nodes, &g.triangles, &g.shading, &g.vertices, &g.materials, &g.textures, &g.texels, &g.lights,
                    &g.sceneData, &g.environmentTexels, &g.environmentRowCdf, &g.environmentColumnCdf, &g.environmentMap,
                    &g.emitterTree, &g.emitterTrails})
    b->reset();
}

}  // namespace manylight
