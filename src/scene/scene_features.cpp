#include "scene/scene_features.h"
#include "scene/scene_lights.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <vector>

namespace manylight {

namespace {

// Every shader feature bit once: its name, and for a texture slot the material's field that fills it.
struct ShaderFeature {
  uint32_t bit;
  const char* name;
  uint32_t gpu::Material::*texture = nullptr;
};
constexpr ShaderFeature kShaderFeatures[] = {
    {gpu::SCENE_FEATURE_BASE_COLOR_TEXTURE, "base colour textures", &gpu::Material::baseColorTexture},
    {gpu::SCENE_FEATURE_METALLIC_ROUGHNESS_TEXTURE, "metallic-roughness textures", &gpu::Material::metallicRoughnessTexture},
    {gpu::SCENE_FEATURE_EMISSIVE_TEXTURE, "emission textures", &gpu::Material::emissiveTexture},
    {gpu::SCENE_FEATURE_SPECULAR_TEXTURE, "specular textures", &gpu::Material::specularTexture},
    {gpu::SCENE_FEATURE_SPECULAR_COLOR_TEXTURE, "specular colour textures", &gpu::Material::specularColorTexture},
    {gpu::SCENE_FEATURE_ANISOTROPY_TEXTURE, "anisotropy textures", &gpu::Material::anisotropyTexture},
    {gpu::SCENE_FEATURE_ANISOTROPY, "anisotropy"},
    {gpu::SCENE_FEATURE_SPECULAR_LOBE, "specular lobe"},
    {gpu::SCENE_FEATURE_TRIANGLE_LIGHTS, "triangle lights"},
    {gpu::SCENE_FEATURE_POINT_LIGHTS, "point lights"},
    {gpu::SCENE_FEATURE_SPOT_LIGHTS, "spot lights"},
    {gpu::SCENE_FEATURE_DIRECTIONAL_LIGHTS, "directional lights"},
    {gpu::SCENE_FEATURE_ENVIRONMENT, "environment light"},
    {gpu::SCENE_FEATURE_NORMAL_TEXTURE, "normal maps", &gpu::Material::normalTexture},
    {gpu::SCENE_FEATURE_ALPHA, "alpha cut-outs"},
    {gpu::SCENE_FEATURE_VERTEX_EXTRAS, "second texture coordinates or vertex colours"},
    {gpu::SCENE_FEATURE_TRANSMISSION_TEXTURE, "transmission textures", &gpu::Material::transmissionTexture},
    {gpu::SCENE_FEATURE_TRANSMISSION, "glass"},
    {gpu::SCENE_FEATURE_IOR, "indices of refraction other than 1.5"},
};

}  // namespace

uint32_t sceneFeatureBits(const SceneFeatures& f) {
  uint32_t bits = f.textureSlots;
  if (f.anisotropic) bits |= gpu::SCENE_FEATURE_ANISOTROPY;
  if (f.specularLobe) bits |= gpu::SCENE_FEATURE_SPECULAR_LOBE;
  if (f.emissiveTriangles) bits |= gpu::SCENE_FEATURE_TRIANGLE_LIGHTS;
  if (f.pointLights) bits |= gpu::SCENE_FEATURE_POINT_LIGHTS;
  if (f.spotLights) bits |= gpu::SCENE_FEATURE_SPOT_LIGHTS;
  if (f.directionalLights) bits |= gpu::SCENE_FEATURE_DIRECTIONAL_LIGHTS;
  if (f.environment) bits |= gpu::SCENE_FEATURE_ENVIRONMENT;
  if (f.alphaTested) bits |= gpu::SCENE_FEATURE_ALPHA;
  if (f.vertexExtras) bits |= gpu::SCENE_FEATURE_VERTEX_EXTRAS;
  if (f.glass) bits |= gpu::SCENE_FEATURE_TRANSMISSION;
  if (f.otherIor) bits |= gpu::SCENE_FEATURE_IOR;
  return bits;
}

std::string describeFeatureBits(uint32_t bits) {
  std::string out;
  for (const ShaderFeature& f : kShaderFeatures)
    if (bits & f.bit) out += (out.empty() ? "" : ", ") + std::string(f.name);
  return out.empty() ? "none" : out;
}

bool isAlphaTested(const gpu::Material& m) {
  return (m.flags & (gpu::MATERIAL_ALPHA_MASK | gpu::MATERIAL_ALPHA_BLEND)) != 0;
}

bool isGlass(const gpu::Material& m) { return m.transmission > 0 && m.metallic < 1; }

bool mayCastCaustics(const gpu::Material& m) {
  if (isGlass(m)) return true;  // light paths and camera paths go through it (glass.glsl)
  constexpr float kAlphaMin = 1e-3f;  // brdf.glsl's ALPHA_MIN
  const bool specularLobe = m.metallic > 0 || m.specularFactor > 0;
  return specularLobe && std::max(m.roughness * m.roughness, kAlphaMin) < gpu::CAUSTIC_MAX_ALPHA;
}

namespace {

void findCausticCasters(const Scene& scene, SceneFeatures& f) {
  glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  for (size_t t = 0; t < scene.triangles.size() && t < scene.triangleMaterials.size(); ++t) {
    const uint32_t m = scene.triangleMaterials[t];
    if (m >= scene.materials.size() || !mayCastCaustics(scene.materials[m])) continue;
    f.causticCasterTriangles++;
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = scene.vertices[scene.triangles[t][k]].position;
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
  f.casterBoundsMin = lo;
  f.casterBoundsMax = hi;
}

}  // namespace

SceneFeatures analyseScene(const Scene& scene) {
  SceneFeatures f;
  findCausticCasters(scene, f);
  f.triangles = scene.triangles.size();
  f.brightestLightsShare = brightestLightsShare(scene);
  f.textures = uint32_t(scene.textures.size());
  std::vector<bool> used(scene.materials.size(), false);
  for (size_t t = 0; t < scene.triangleMaterials.size(); ++t) {
    const uint32_t m = scene.triangleMaterials[t];
    if (m >= used.size()) continue;
    used[m] = true;
    const glm::vec3 e = scene.materials[m].emission;
    if (std::max({e.x, e.y, e.z}) > 0) f.emissiveTriangles++;
  }
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    if (!used[m]) continue;
    const gpu::Material& mat = scene.materials[m];
    f.materials++;
    const bool specularLobe = mat.metallic > 0 || mat.specularFactor > 0;
    if (!specularLobe) f.lambert++;
    else f.specularLobe++;
    if (specularLobe && mat.roughness <= kGlossyRoughness) f.glossy++;
    if (specularLobe && mat.roughness < kNearMirrorRoughness) f.nearMirror++;
    if (mat.metallic > 0.5f) f.metallic++;
    if (mat.anisotropyStrength > 0) f.anisotropic++;
    if (isAlphaTested(mat)) f.alphaTested++;
    if (isGlass(mat)) f.glass++;
    if (mat.ior != 1.5f) f.otherIor = true;
    uint32_t slots = 0;
    for (const ShaderFeature& slot : kShaderFeatures)
      if (slot.texture && mat.*slot.texture != gpu::NO_TEXTURE) slots |= slot.bit;
    f.textured += slots != 0;
    f.textureSlots |= slots;
    if (std::max({mat.emission.x, mat.emission.y, mat.emission.z}) > 0) f.emissive++;
  }
  for (const PunctualLight& light : scene.punctualLights) {
    if (light.type == gpu::LIGHT_SPOT) f.spotLights++;
    else if (light.type == gpu::LIGHT_DIRECTIONAL) f.directionalLights++;
    else f.pointLights++;
  }
  f.environment = scene.environment.has_value();
  f.vertexExtras = scene.vertexExtras;
  f.scale = sceneLengthScale(scene.boundsMin, scene.boundsMax);
  return f;
}

namespace {
std::string formatScale(float scale) {
  char text[32];
  snprintf(text, sizeof text, "%g", scale);
  return text;
}
}  // namespace

std::string describeFeatures(const SceneFeatures& f) {
  auto n = [](uint64_t v) { return std::to_string(v); };
  return n(f.materials) + " materials: " + n(f.lambert) + " Lambert, " + n(f.glossy) + " glossy (" +
         n(f.nearMirror) + " near-mirror), " + n(f.metallic) + " metallic, " + n(f.anisotropic) + " anisotropic, " +
         (f.alphaTested ? n(f.alphaTested) + " alpha-tested, " : "") + (f.glass ? n(f.glass) + " glass, " : "") +
         n(f.textured) + " textured (" + n(f.textures) + " textures), " + n(f.emissive) + " emissive; " + n(f.emissiveTriangles) +
         " emissive triangles, " + n(f.pointLights) + " point, " + n(f.spotLights) + " spot, " +
         n(f.directionalLights) + " directional lights" + (f.environment ? ", an environment light" : "") +
         "; scale " + formatScale(f.scale);
}

}  // namespace manylight
