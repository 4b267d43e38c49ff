// Writes small glTF files for tests: meshes (data-URI buffers), materials, punctual lights, a camera.
// Tests mutate document() to make malformed files.
#pragma once
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace manylight::test {

// A pure-Lambert glTF material (metallic 0, specularFactor 0) with optional emission.
nlohmann::json lambertMaterial(glm::vec3 albedo, glm::vec3 emission = glm::vec3(0), bool doubleSided = false);

// Glass of roughness 0 (KHR_materials_transmission, _ior): a thin sheet, or with `volume` a closed volume
// (KHR_materials_volume) whose medium lets attenuationColor through over attenuationDistance (0: none).
nlohmann::json glassMaterial(glm::vec3 tint, float ior, bool volume, glm::vec3 attenuationColor = glm::vec3(1),
                             float attenuationDistance = 0);

class GltfBuilder {
 public:
  int addMaterial(const nlohmann::json& material);
  // An RGBA8 image embedded as a data-URI PNG; returns its glTF texture index.
  int addTexture(uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba);
  // Indexed triangles (uint32 indices). Empty normals or uvs: no NORMAL or TEXCOORD_0 attribute.
  void addMesh(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices, int material,
               const std::vector<glm::vec3>& normals = {}, const std::vector<glm::vec2>& uvs = {});
  // An axis-aligned box, its faces wound outward.
  void addBox(glm::vec3 lo, glm::vec3 hi, int material);
  // Another float attribute (TEXCOORD_1, COLOR_0, ...) of the last mesh added: `components` floats a vertex.
  void addAttribute(const std::string& name, const std::vector<float>& values, int components);
  void addPointLight(glm::vec3 position, glm::vec3 color, float intensity);
  // Any KHR_lights_punctual light object, at `position`, turned by the quaternion (x, y, z, w).
  void addLight(const nlohmann::json& light, glm::vec3 position, glm::vec4 rotation = {0, 0, 0, 1});
  // A camera at `position` looking along -z (the glTF camera convention), turned by `yawRadians` about y.
  void setCamera(glm::vec3 position, float yfov, float yawRadians = 0);
  void setCamera(glm::vec3 position, float yfov, glm::vec4 rotation);

  nlohmann::json document() const;
  static std::string write(const nlohmann::json& document, const std::string& path);
  std::string write(const std::string& path) const { return write(document(), path); }
  // The same scene as a .glb: JSON chunk plus the buffer as the BIN chunk.
  std::string writeGlb(const std::string& path) const;
  // Any document as a .glb: its first buffer (a data URI) becomes the BIN chunk.
  static std::string writeGlb(nlohmann::json document, const std::string& path);

 private:
  int addAccessor(const void* data, size_t bytes, size_t count, int componentType, const char* type);
  std::vector<uint8_t> blob_;
  nlohmann::json accessors_ = nlohmann::json::array(), views_ = nlohmann::json::array();
  nlohmann::json meshes_ = nlohmann::json::array(), nodes_ = nlohmann::json::array();
  nlohmann::json materials_ = nlohmann::json::array(), lights_ = nlohmann::json::array();
  nlohmann::json cameras_ = nlohmann::json::array();
  nlohmann::json images_ = nlohmann::json::array(), textures_ = nlohmann::json::array();
};

// The quaternion (x, y, z, w) that turns -z (where glTF lights and cameras point) to the unit direction d.
glm::vec4 turnMinusZTo(glm::vec3 d);

// Quaternion (x, y, z, w) that turns -z (where glTF lights and cameras point) straight down to -y.
inline const glm::vec4 kLookDown = {-0.70710678f, 0, 0, 0.70710678f};

// A closed icosphere (subdivided icosahedron, shared vertices). `inward` winds it to face its centre.
void icosphere(int subdivisions, float radius, bool inward, std::vector<glm::vec3>& positions,
               std::vector<uint32_t>& indices);

nlohmann::json readJson(const std::string& path);

// The same scene under one more root node that translates and uniformly scales everything, camera and
// lights included. Point and spot intensities (W/sr) scale with s^2 so the irradiance they give at the
// scaled distances, and so the image, stays the same; area-light radiance and directional irradiance do
// not depend on the scene's size.
nlohmann::json transformed(nlohmann::json doc, glm::vec3 translation, double scale);

std::string base64(const std::vector<uint8_t>& bytes);
std::vector<uint8_t> base64Decode(const std::string& text);  // stops at '=' or any other character

}  // namespace manylight::test
