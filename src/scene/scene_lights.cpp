#include "scene/scene_lights.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace manylight {
namespace {

float luminance(glm::vec3 c) { return glm::dot(c, glm::vec3(0.2126f, 0.7152f, 0.0722f)); }

// Emitted power (luminance-weighted) of each light, the basis of its selection probability.
// Area: pi * L * A per emitting side (Lambertian emitter). Point: 4 pi I. Spot: 2 pi I (1 - cos(mid-cone)),
// the power inside the cone halfway between inner and outer. Directional: E * pi R^2 with R the radius of
// the scene's bounding sphere, the cross-section it lights; the environment likewise, pi R^2 times its
// radiance's integral over the sphere.
float estimatedPower(const gpu::Light& light, glm::vec3 emission, bool doubleSided, float sceneRadius) {
  switch (light.type) {
    case gpu::LIGHT_TRIANGLE: return float(M_PI) * luminance(emission) * light.area * (doubleSided ? 2.f : 1.f);
    case gpu::LIGHT_POINT: return 4 * float(M_PI) * luminance(light.intensity);
    case gpu::LIGHT_SPOT: return 2 * float(M_PI) * luminance(light.intensity) * (1 - 0.5f * (light.cosInner + light.cosOuter));
    default: return float(M_PI) * sceneRadius * sceneRadius * luminance(light.intensity);
  }
}

}  // namespace

float brightestLightsShare(const Scene& scene) {
  const float sceneRadius = 0.5f * glm::length(scene.boundsMax - scene.boundsMin);
  std::vector<float> power;
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const gpu::Material& m = scene.materials[scene.triangleMaterials[t]];
    if (glm::all(glm::equal(m.emission, glm::vec3(0)))) continue;
    const glm::uvec3 v = scene.triangles[t];
    gpu::Light light{};
    light.type = gpu::LIGHT_TRIANGLE;
    const glm::vec3 a = scene.vertices[v.x].position;
    light.area = 0.5f * glm::length(glm::cross(scene.vertices[v.y].position - a, scene.vertices[v.z].position - a));
    power.push_back(estimatedPower(light, m.emission, m.flags & gpu::MATERIAL_DOUBLE_SIDED, sceneRadius));
  }
  for (const PunctualLight& pl : scene.punctualLights) {
    if (pl.type == gpu::LIGHT_DIRECTIONAL) continue;
    gpu::Light light{};
    light.type = pl.type;
    light.intensity = pl.intensity;
    light.cosInner = pl.cosInner;
    light.cosOuter = pl.cosOuter;
    power.push_back(estimatedPower(light, glm::vec3(0), false, sceneRadius));
  }
  return brightestShareOf(std::move(power));
}

float brightestShareOf(std::vector<float> power) {
  std::erase_if(power, [](float p) { return !(p > 0); });
  if (power.empty()) return 0;
  const size_t brightest = std::max<size_t>(1, power.size() / 100);
  std::nth_element(power.begin(), power.begin() + std::ptrdiff_t(brightest - 1), power.end(), std::greater<float>());
  double top = 0, rest = 0;
  for (size_t i = 0; i < power.size(); ++i) (i < brightest ? top : rest) += power[i];
  return float(top / (top + rest));
}

std::vector<gpu::Light> buildLightList(const Scene& scene, std::span<const gpu::TriangleGeometry> orderedTriangles,
                                       std::span<gpu::TriangleShading> shading) {
  std::vector<gpu::Light> lights;
  std::vector<float> power;
  float sceneRadius = 0.5f * glm::length(scene.boundsMax - scene.boundsMin);
  for (uint32_t t = 0; t < shading.size(); ++t) {
    shading[t].lightIndex = gpu::NO_LIGHT;
    const gpu::Material& m = scene.materials[shading[t].materialIndex];
    if (glm::all(glm::equal(m.emission, glm::vec3(0)))) continue;
    gpu::Light light{};
    light.type = gpu::LIGHT_TRIANGLE;
    light.triangle = t;
    light.area = 0.5f * glm::length(glm::cross(orderedTriangles[t].edge1, orderedTriangles[t].edge2));
    float p = estimatedPower(light, m.emission, m.flags & gpu::MATERIAL_DOUBLE_SIDED, sceneRadius);
    if (!(p > 0)) continue;
    shading[t].lightIndex = uint32_t(lights.size());
    lights.push_back(light);
    power.push_back(p);
  }
  // The finite lights (those with a position) first, the emitter tree's range; then the directional ones.
  std::vector<PunctualLight> punctual = scene.punctualLights;
  std::stable_partition(punctual.begin(), punctual.end(), [](const PunctualLight& pl) { return pl.type != gpu::LIGHT_DIRECTIONAL; });
  for (const PunctualLight& pl : punctual) {
    gpu::Light light{};
    light.type = pl.type;
    light.position = pl.position;
    light.direction = pl.direction;
    light.intensity = pl.intensity;
    light.cosInner = pl.cosInner;
    light.cosOuter = pl.cosOuter;
    float p = estimatedPower(light, glm::vec3(0), false, sceneRadius);
    if (!(p > 0)) continue;
    lights.push_back(light);
    power.push_back(p);
  }
  if (scene.environment && scene.environment->luminanceIntegral > 0) {
    gpu::Light light{};
    light.type = gpu::LIGHT_ENVIRONMENT;
    lights.push_back(light);
    power.push_back(float(M_PI * sceneRadius * sceneRadius * scene.environment->luminanceIntegral));
  }
  double total = 0;
  for (float p : power) total += p;
  double running = 0;
  for (size_t i = 0; i < lights.size(); ++i) {
    lights[i].probability = float(power[i] / total);
    running += power[i];
    lights[i].cdf = float(running / total);
  }
  if (!lights.empty()) lights.back().cdf = 1.0f;  // selectLight's search must always land on a light
  return lights;
}

}  // namespace manylight
