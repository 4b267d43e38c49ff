#include "gpu_scene.h"

#include <chrono>

#include "scene_lights.h"

namespace manylight {

GpuScene uploadScene(VulkanContext& ctx, const Scene& scene) {
  GpuScene g;
  std::vector<gpu::TriangleGeometry> geometry;
  geometry.reserve(scene.triangles.size());
  for (glm::uvec3 t : scene.triangles)
    geometry.push_back(makeTriangleGeometry(scene.vertices[t.x].position, scene.vertices[t.y].position,
                                            scene.vertices[t.z].position));
  auto start = std::chrono::steady_clock::now();
  g.bvh = buildBvh(geometry);
  g.summary.bvhBuildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  g.ordered = reorderTriangles(g.bvh, geometry);

  std::vector<gpu::TriangleShading> shading;
  shading.reserve(scene.triangles.size());
  for (uint32_t t : g.bvh.triangleOrder) shading.push_back({scene.triangles[t], scene.triangleMaterials[t], gpu::NO_LIGHT});
  std::vector<gpu::Light> lights = buildLightList(scene, g.ordered, shading);

  std::vector<gpu::TextureInfo> textureInfos;
  std::vector<uint32_t> texels;
  for (const SceneTexture& t : scene.textures) {
    textureInfos.push_back({uint32_t(texels.size()), t.width, t.height, 0});
    texels.insert(texels.end(), t.texels.begin(), t.texels.end());
  }

  g.nodes = createBufferWith<gpu::BvhNode>(ctx, g.bvh.nodes, "bvh nodes");
  g.triangles = createBufferWith<gpu::TriangleGeometry>(ctx, g.ordered, "triangles");
  g.shading = createBufferWith<gpu::TriangleShading>(ctx, shading, "triangle shading");
  g.vertices = createBufferWith<gpu::Vertex>(ctx, scene.vertices, "vertices");
  g.materials = createBufferWith<gpu::Material>(ctx, scene.materials, "materials");
  g.textures = createBufferWith<gpu::TextureInfo>(ctx, textureInfos, "texture infos");
  g.texels = createBufferWith<uint32_t>(ctx, texels, "texels");
  g.lights = createBufferWith<gpu::Light>(ctx, lights, "lights");
  g.sceneData = createBuffer(ctx, sizeof(gpu::SceneData), "scene data");

  g.data.nodes = g.nodes.address;
  g.data.triangles = g.triangles.address;
  g.data.shading = g.shading.address;
  g.data.vertices = g.vertices.address;
  g.data.materials = g.materials.address;
  g.data.textures = g.textures.address;
  g.data.texels = g.texels.address;
  g.data.lights = g.lights.address;
  g.data.lightCount = uint32_t(lights.size());
  g.data.triangleCount = uint32_t(scene.triangles.size());
  g.data.boundsMin = scene.boundsMin;
  g.data.boundsMax = scene.boundsMax;
  g.data.scale = sceneLengthScale(scene.boundsMin, scene.boundsMax);
  g.camera = scene.camera;
  setCamera(ctx, g, makeCamera(scene.camera, 1, 1));

  g.summary.triangles = scene.triangles.size();
  g.summary.vertices = scene.vertices.size();
  g.summary.materials = scene.materials.size();
  g.summary.textures = scene.textures.size();
  g.summary.punctualLights = scene.punctualLights.size();
  for (auto& l : lights) g.summary.emissiveTriangles += l.type == gpu::LIGHT_TRIANGLE;
  for (const auto& t : g.ordered) g.summary.surfaceArea += 0.5 * glm::length(glm::cross(t.edge1, t.edge2));
  g.summary.bvhNodes = g.bvh.nodes.size();
  g.summary.bvhDepth = g.bvh.depth;
  return g;
}

std::vector<SpecConstant> sceneFeatureConstants(const GpuScene& g) {
  return {{gpu::SPEC_SCENE_HAS_TEXTURES, g.summary.textures > 0 ? 1u : 0u}};
}

void setCamera(VulkanContext& ctx, GpuScene& g, const gpu::Camera& camera) {
  g.data.camera = camera;
  uploadBytes(ctx, g.sceneData, &g.data, sizeof(g.data));
}

void setImageSize(VulkanContext& ctx, GpuScene& g, uint32_t width, uint32_t height) {
  setCamera(ctx, g, makeCamera(g.camera, width, height));
}

void destroyGpuScene(VulkanContext& ctx, GpuScene& g) {
  for (Buffer* b : {&g.nodes, &g.triangles, &g.shading, &g.vertices, &g.materials, &g.textures, &g.texels, &g.lights,
                    &g.sceneData})
    destroyBuffer(ctx, *b);
}

}  // namespace manylight
