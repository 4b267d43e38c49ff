#include "scene/scene.h"

#include <algorithm>
#include <cmath>

namespace manylight {

gpu::Camera makeCamera(const SceneCamera& c, uint32_t width, uint32_t height) {
  gpu::Camera cam{};
  cam.position = c.position;
  cam.forward = glm::normalize(c.forward);
  cam.right = glm::normalize(glm::cross(cam.forward, c.up));
  cam.up = glm::cross(cam.right, cam.forward);
  cam.tanHalfFovY = std::tan(c.yfov * 0.5f);
  cam.aspect = float(width) / float(height);
  return cam;
}

float sceneLengthScale(glm::vec3 boundsMin, glm::vec3 boundsMax) {
  glm::vec3 extent = boundsMax - boundsMin;
  float largest = std::max({extent.x, extent.y, extent.z});
  if (!(largest > 0) || !std::isfinite(largest)) return 1.0f;
  return std::exp2(std::ceil(std::log2(largest)));
}

gpu::Material defaultMaterial() {
  gpu::Material m{};
  m.baseColorFactor = glm::vec4(1);
  m.emission = glm::vec3(0);
  m.metallic = 1;
  m.roughness = 1;
  m.specularFactor = 1;
  m.specularColor = glm::vec3(1);
  m.anisotropyStrength = 0;
  m.anisotropyRotation = 0;
  m.flags = 0;
  m.baseColorTexture = m.metallicRoughnessTexture = m.emissiveTexture = gpu::NO_TEXTURE;
  m.specularTexture = m.specularColorTexture = m.anisotropyTexture = gpu::NO_TEXTURE;
  return m;
}

}  // namespace manylight
