#include "scene/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace manylight {

gpu::Camera makeCamera(const SceneCamera& c, const Film& film) {
  gpu::Camera cam{};
  cam.position = c.position;
  cam.forward = glm::normalize(c.forward);
  cam.right = glm::normalize(glm::cross(cam.forward, c.up));
  cam.up = glm::cross(cam.right, cam.forward);
  cam.tanHalfFovY = std::tan(c.yfov * 0.5f);
  cam.aspect = float(film.frameWidth) / float(film.frameHeight);
  cam.frameSize = {film.frameWidth, film.frameHeight};
  cam.windowOrigin = {film.x0, film.y0};
  cam.windowSize = {film.width, film.height};
  return cam;
}

std::string describeCamera(const Scene& scene) {
  const SceneCamera& c = scene.camera;
  const glm::dvec3 at = glm::dvec3(c.position) + scene.origin;
  char text[256];
  snprintf(text, sizeof text, "at %g,%g,%g looking along %g,%g,%g, up %g,%g,%g, vertical field of view %.3g degrees%s",
           at.x, at.y, at.z, c.forward.x, c.forward.y, c.forward.z, c.up.x, c.up.y, c.up.z, c.yfov * 180 / M_PI,
           c.fromFile ? "" : " (framed from +Z: the file has no camera)");
  return text;
}

float sceneLengthScale(glm::vec3 boundsMin, glm::vec3 boundsMax) {
  glm::vec3 extent = boundsMax - boundsMin;
  float largest = std::max({extent.x, extent.y, extent.z});
  if (!(largest > 0) || !std::isfinite(largest)) return 1.0f;
  return std::exp2(std::ceil(std::log2(largest)));
}

bool TextureView::operator<(const TextureView& o) const {
  auto key = [](const TextureView& v) {
    return std::tuple(v.image, v.sampling, v.transformRow0.x, v.transformRow0.y, v.transformRow0.z, v.transformRow1.x,
                      v.transformRow1.y, v.transformRow1.z);
  };
  return key(*this) < key(o);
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
  m.baseColorTexture = m.metallicRoughnessTexture = m.emissiveTexture = gpu::NO_TEXTURE;
  m.specularTexture = m.specularColorTexture = m.anisotropyTexture = m.normalTexture = gpu::NO_TEXTURE;
  m.normalScale = 1;
  m.alphaCutoff = 0.5f;
  m.transmission = 0;
  m.ior = 1.5f;
  m.transmissionTexture = gpu::NO_TEXTURE;
  m.attenuation = glm::vec3(0);
  m.flags = gpu::MATERIAL_THIN_WALLED;  // KHR_materials_volume's default thicknessFactor is 0
  return m;
}

}  // namespace manylight
