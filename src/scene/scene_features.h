// Scene analysis: the facts about a scene that decide which effects a render
// must simulate, computed once on the host from the loaded scene, without a device. Materials are
// counted when at least one triangle uses them.
#pragma once
#include <cstdint>
#include <string>

#include "scene/scene.h"

namespace manylight {

// Roughness up to which a lobe is glossy: GGX alpha <= 0.09, a lobe that a VPL turns into a spike and
// clamping then removes (the seed's "Glossy VPL emission: illumination spikes").
constexpr float kGlossyRoughness = 0.3f;
// Roughness below which a lobe is a near-mirror (alpha 2.5e-3): row-column sampling cannot cluster the
// lights such a receiver reflects (docs/methods/mrcs.md).
constexpr float kNearMirrorRoughness = 0.05f;

struct SceneFeatures {
  uint32_t materials = 0;    // used by some triangle
  uint32_t lambert = 0;      // no specular lobe at all (dielectric with specularFactor 0)
  uint32_t glossy = 0;       // a specular lobe with roughness <= kGlossyRoughness (near-mirrors included)
  uint32_t nearMirror = 0;   // roughness below kNearMirrorRoughness
  uint32_t metallic = 0;     // metallic > 0.5: no diffuse lobe to speak of
  uint32_t anisotropic = 0;  // KHR_materials_anisotropy strength > 0
  uint32_t textured = 0;     // any texture
  uint32_t alphaTested = 0;  // alphaMode MASK or BLEND: rays may pass through its surfaces
  uint32_t emissive = 0;     // emission > 0
  uint32_t glass = 0;        // KHR_materials_transmission > 0 on a dielectric base (isGlass)
  uint32_t textures = 0;     // in the file (the shaders' texture code is specialised on this)
  uint64_t triangles = 0, emissiveTriangles = 0;
  uint32_t pointLights = 0, spotLights = 0, directionalLights = 0;
  bool environment = false;  // an environment light (scene/environment.h)
  bool vertexExtras = false;  // TEXCOORD_1 or COLOR_0 somewhere
  bool otherIor = false;      // a KHR_materials_ior index other than glTF's 1.5
  uint32_t specularLobe = 0;  // metallic > 0 or specularFactor > 0: materials - lambert
  uint32_t textureSlots = 0;  // gpu::SCENE_FEATURE_*_TEXTURE bits of the slots some used material fills
  float scale = 1;           // sceneLengthScale
  // Triangles whose material may be a caustic caster (mayCastCaustics), and their bounds (empty: min > max).
  uint64_t causticCasterTriangles = 0;
  glm::vec3 casterBoundsMin{0}, casterBoundsMax{0};

  // Of the finite lights' power, the share of the brightest 1 % of them (scene_lights.h).
  float brightestLightsShare = 0;

  uint32_t lights() const {
    return uint32_t(emissiveTriangles) + pointLights + spotLights + directionalLights + (environment ? 1 : 0);
  }
};

SceneFeatures analyseScene(const Scene& scene);

// alphaMode MASK or BLEND: the material's triangles are TRIANGLE_ALPHA_TESTED.
bool isAlphaTested(const gpu::Material& material);

// Transmission > 0 where the material is not all metal: some of its surface is glass (glass.glsl).
bool isGlass(const gpu::Material& material);

// Whether some point of a surface of this material may be a caustic caster (scene.glsl's isCausticCaster:
// a specular lobe narrower than CAUSTIC_MAX_ALPHA, or glass). Textures only scale the factors down, so the factors
// decide: a material this says no to is never a caster anywhere.
bool mayCastCaustics(const gpu::Material& material);

// The SPEC_SCENE_FEATURES bits of the shaders this scene needs (scene_types.h): a feature's code is
// compiled out of every pipeline when no triangle of the scene uses it.
uint32_t sceneFeatureBits(const SceneFeatures& features);
// "specular lobe, anisotropy, triangle lights" or "none": the bits by name, for stats and the plan.
std::string describeFeatureBits(uint32_t bits);

// "12 materials: 7 Lambert, 3 glossy (1 near-mirror), 2 metallic, 1 anisotropic, 0 textured, 1 emissive;
// 2 emissive triangles, 0 point, 1 spot, 0 directional lights; scale 8"
std::string describeFeatures(const SceneFeatures& features);

}  // namespace manylight
