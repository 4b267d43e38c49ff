// The scene on the host, after loading and before upload: world-space triangles, materials, textures,
// punctual lights and the camera. Everything the device sees is derived from this.
#pragma once
#include <glm/glm.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include <optional>

#include "scene/environment.h"
#include "shaders/lib/scene_types.h"

namespace manylight {

// A problem with the scene file: the message names the file and the glTF element (a JSON pointer).
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A decoded image.
struct SceneTexture {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint32_t> texels;  // RGBA8, R in the lowest byte (GLSL unpackUnorm4x8)
};

// A texture as a material slot uses it (gpu::TextureInfo without its place in the texel buffer): an
// image, its sampler's TEXTURE_* bits, and the affine map of its texture coordinates.
struct TextureView {
  uint32_t image = 0;  // index into Scene::textures
  uint32_t sampling = 0;
  glm::vec3 transformRow0{1, 0, 0};
  glm::vec3 transformRow1{0, 1, 0};
  bool operator<(const TextureView& o) const;
};

struct PunctualLight {
  uint32_t type = gpu::LIGHT_POINT;
  glm::vec3 position{0};
  glm::vec3 direction{0, 0, -1};  // the direction light travels
  glm::vec3 intensity{0};         // color * intensity: W/sr (point, spot) or W/m^2 (directional), linear RGB
  float cosInner = 1;
  float cosOuter = 0;
};

struct SceneCamera {
  glm::vec3 position{0};
  glm::vec3 forward{0, 0, -1};
  glm::vec3 up{0, 1, 0};
  float yfov = 0.8f;      // radians
  bool fromFile = false;  // false: framed automatically from the scene bounds (true: the file's or the command line's)
};

struct Scene {
  std::string name;  // file name
  std::string path;
  std::vector<gpu::Vertex> vertices;
  std::vector<glm::uvec3> triangles;       // counter-clockwise = front face
  std::vector<uint32_t> triangleMaterials;
  std::vector<gpu::Material> materials;
  std::vector<SceneTexture> textures;      // the images
  std::vector<TextureView> textureViews;   // what materials' texture fields index
  bool vertexExtras = false;               // some primitive has TEXCOORD_1 or COLOR_0 (SCENE_FEATURE_VERTEX_EXTRAS)
  std::vector<PunctualLight> punctualLights;
  std::optional<Environment> environment;  // given on the command line, not by the file
  SceneCamera camera;
  glm::vec3 boundsMin{0};
  glm::vec3 boundsMax{0};
  // Positions above are relative to this point of the file's world space (the centre of its bounds, see
  // gltf_loader.cpp: rebaseToOrigin), so that far-off scenes keep their precision.
  glm::dvec3 origin{0};
  std::vector<std::string> warnings;
};

// "at 0,1,5 looking along 0,0,-1, up 0,1,0, vertical field of view 45.8 degrees": in the file's world
// space, and "(framed from +Z: the file has no camera)" where it was framed.
std::string describeCamera(const Scene& scene);

// The pixels a render's image holds of the camera's whole frame: all of it, or a window (--crop) whose
// pixels are traced as the whole frame's render traces them (film.glsl), so windows tile its image.
struct Film {
  uint32_t frameWidth = 1, frameHeight = 1;
  uint32_t x0 = 0, y0 = 0, width = 1, height = 1;  // the window: frame pixels [x0, x0 + width) x [y0, y0 + height)
  static Film whole(uint32_t width, uint32_t height) { return Film{width, height, 0, 0, width, height}; }
  bool isWhole() const { return width == frameWidth && height == frameHeight; }
  uint64_t framePixels() const { return uint64_t(frameWidth) * frameHeight; }
};

// The pinhole camera for a film (the aspect of its whole frame, as glTF asks of the output size).
gpu::Camera makeCamera(const SceneCamera& camera, const Film& film);

// SceneData.scale: the largest extent of the bounds rounded up to a power of two (1 for empty or
// degenerate bounds). Length tolerances in the shaders are relative to it.
float sceneLengthScale(glm::vec3 boundsMin, glm::vec3 boundsMax);

// A material with the glTF defaults (white, metallic 1, roughness 1, specular 1), as the spec fixes them.
gpu::Material defaultMaterial();

}  // namespace manylight
