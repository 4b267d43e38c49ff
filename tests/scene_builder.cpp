#include "scene_builder.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include <stb_image_write.h>

namespace manylight::test {

using json = nlohmann::json;

json lambertMaterial(glm::vec3 albedo, glm::vec3 emission, bool doubleSided) {
  json m = {{"pbrMetallicRoughness", {{"baseColorFactor", {albedo.x, albedo.y, albedo.z, 1.0}}, {"metallicFactor", 0.0}}},
            {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}},
            {"doubleSided", doubleSided}};
  float strength = std::max({emission.x, emission.y, emission.z, 0.0f});
  if (strength > 0) {
    glm::vec3 factor = emission / strength;  // emissiveFactor must stay in [0, 1]
    m["emissiveFactor"] = {factor.x, factor.y, factor.z};
    m["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", strength}};
  }
  return m;
}

int GltfBuilder::addMaterial(const json& material) {
  materials_.push_back(material);
  return int(materials_.size()) - 1;
}

int GltfBuilder::addTexture(uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba) {
  std::vector<uint8_t> png;
  auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  stbi_write_png_to_func(append, &png, int(width), int(height), 4, rgba.data(), int(width * 4));
  images_.push_back({{"uri", "data:image/png;base64," + base64(png)}});
  textures_.push_back({{"source", images_.size() - 1}});
  return int(textures_.size()) - 1;
}

int GltfBuilder::addAccessor(const void* data, size_t bytes, size_t count, int componentType, const char* type) {
  while (blob_.size() % 4) blob_.push_back(0);
  size_t offset = blob_.size();
  blob_.resize(offset + bytes);
  memcpy(blob_.data() + offset, data, bytes);
  views_.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
  accessors_.push_back({{"bufferView", views_.size() - 1}, {"componentType", componentType}, {"count", count}, {"type", type}});
  return int(accessors_.size()) - 1;
}

void GltfBuilder::addMesh(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices, int material,
                          const std::vector<glm::vec3>& normals, const std::vector<glm::vec2>& uvs) {
  json attributes;
  int pos = addAccessor(positions.data(), positions.size() * 12, positions.size(), 5126, "VEC3");
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (auto p : positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  accessors_[pos]["min"] = {lo.x, lo.y, lo.z};
  accessors_[pos]["max"] = {hi.x, hi.y, hi.z};
  attributes["POSITION"] = pos;
  if (!normals.empty()) attributes["NORMAL"] = addAccessor(normals.data(), normals.size() * 12, normals.size(), 5126, "VEC3");
  if (!uvs.empty()) attributes["TEXCOORD_0"] = addAccessor(uvs.data(), uvs.size() * 8, uvs.size(), 5126, "VEC2");
  int idx = addAccessor(indices.data(), indices.size() * 4, indices.size(), 5125, "SCALAR");
  json primitive = {{"attributes", attributes}, {"indices", idx}};
  if (material >= 0) primitive["material"] = material;
  meshes_.push_back({{"primitives", {primitive}}});
  nodes_.push_back({{"mesh", meshes_.size() - 1}});
}

void GltfBuilder::addAttribute(const std::string& name, const std::vector<float>& values, int components) {
  static const char* const kTypes[] = {"SCALAR", "VEC2", "VEC3", "VEC4"};
  const size_t count = values.size() / components;
  meshes_.back()["primitives"][0]["attributes"][name] =
      addAccessor(values.data(), values.size() * 4, count, 5126, kTypes[components - 1]);
}

void GltfBuilder::addPointLight(glm::vec3 position, glm::vec3 color, float intensity) {
  addLight({{"type", "point"}, {"color", {color.x, color.y, color.z}}, {"intensity", intensity}}, position);
}

void GltfBuilder::addLight(const json& light, glm::vec3 position, glm::vec4 rotation) {
  lights_.push_back(light);
  nodes_.push_back({{"translation", {position.x, position.y, position.z}},
                    {"rotation", {rotation.x, rotation.y, rotation.z, rotation.w}},
                    {"extensions", {{"KHR_lights_punctual", {{"light", lights_.size() - 1}}}}}});
}

void GltfBuilder::setCamera(glm::vec3 position, float yfov, float yaw) {
  setCamera(position, yfov, glm::vec4(0, std::sin(yaw / 2), 0, std::cos(yaw / 2)));
}

void GltfBuilder::setCamera(glm::vec3 position, float yfov, glm::vec4 rotation) {
  cameras_ = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", yfov}, {"znear", 0.01}}}}});
  nodes_.push_back({{"camera", 0},
                    {"translation", {position.x, position.y, position.z}},
                    {"rotation", {rotation.x, rotation.y, rotation.z, rotation.w}}});
}

json GltfBuilder::document() const {
  json nodeList = json::array();
  for (size_t i = 0; i < nodes_.size(); ++i) nodeList.push_back(i);
  json doc = {{"asset", {{"version", "2.0"}}},
              {"scene", 0},
              {"scenes", {{{"nodes", nodeList}}}},
              {"nodes", nodes_},
              {"meshes", meshes_},
              {"materials", materials_},
              {"accessors", accessors_},
              {"bufferViews", views_},
              {"buffers", {{{"byteLength", blob_.size()}, {"uri", "data:application/octet-stream;base64," + base64(blob_)}}}},
              {"extensionsUsed", {"KHR_materials_specular", "KHR_materials_emissive_strength"}}};
  if (!cameras_.empty()) doc["cameras"] = cameras_;
  if (!textures_.empty()) {
    doc["images"] = images_;
    doc["textures"] = textures_;
  }
  if (!lights_.empty()) {
    doc["extensions"] = {{"KHR_lights_punctual", {{"lights", lights_}}}};
    doc["extensionsUsed"].push_back("KHR_lights_punctual");
  }
  return doc;
}

std::string GltfBuilder::write(const json& document, const std::string& path) {
  std::ofstream(path) << document.dump(1);
  return path;
}

std::string GltfBuilder::writeGlb(const std::string& path) const { return writeGlb(document(), path); }

std::string GltfBuilder::writeGlb(json doc, const std::string& path) {
  const std::string uri = doc["buffers"][0]["uri"];
  std::vector<uint8_t> bin = base64Decode(uri.substr(uri.find(',') + 1));
  doc["buffers"][0].erase("uri");
  std::string text = doc.dump();
  while (text.size() % 4) text += ' ';  // chunks are 4-byte aligned; JSON pads with spaces
  while (bin.size() % 4) bin.push_back(0);
  uint32_t header[3] = {0x46546C67u /* glTF */, 2, uint32_t(12 + 8 + text.size() + 8 + bin.size())};
  uint32_t jsonChunk[2] = {uint32_t(text.size()), 0x4E4F534Au /* JSON */};
  uint32_t binChunk[2] = {uint32_t(bin.size()), 0x004E4942u /* BIN */};
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(header), sizeof(header));
  out.write(reinterpret_cast<const char*>(jsonChunk), sizeof(jsonChunk));
  out.write(text.data(), std::streamsize(text.size()));
  out.write(reinterpret_cast<const char*>(binChunk), sizeof(binChunk));
  out.write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
  return path;
}

glm::vec4 turnMinusZTo(glm::vec3 d) {
  const glm::vec3 from(0, 0, -1), axis = glm::cross(from, d);
  const float w = 1 + glm::dot(from, d);
  if (w < 1e-6f) return {0, 1, 0, 0};  // d = +z: half a turn about y
  const glm::vec4 q(axis, w);
  return q / glm::length(q);
}

std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = bytes[i] << 16 | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) | (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return out;
}

std::vector<uint8_t> base64Decode(const std::string& text) {
  static const std::string table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    size_t v = table.find(c);
    if (v == std::string::npos) break;  // '=' padding or the end
    bits = bits << 6 | uint32_t(v);
    if ((count += 6) >= 8) out.push_back(uint8_t(bits >> (count -= 8)));
  }
  return out;
}

nlohmann::json glassMaterial(glm::vec3 tint, float ior, bool volume, glm::vec3 attenuationColor, float attenuationDistance) {
  nlohmann::json m = {{"pbrMetallicRoughness", {{"baseColorFactor", {tint.x, tint.y, tint.z, 1.0}},
                                                {"metallicFactor", 0.0}, {"roughnessFactor", 0.0}}}};
  m["extensions"]["KHR_materials_transmission"] = {{"transmissionFactor", 1.0}};
  m["extensions"]["KHR_materials_ior"] = {{"ior", ior}};
  if (volume) {
    nlohmann::json v = {{"thicknessFactor", 1.0}, {"attenuationColor", {attenuationColor.x, attenuationColor.y, attenuationColor.z}}};
    if (attenuationDistance > 0) v["attenuationDistance"] = attenuationDistance;
    m["extensions"]["KHR_materials_volume"] = v;
  }
  return m;
}

void GltfBuilder::addBox(glm::vec3 lo, glm::vec3 hi, int material) {
  std::vector<glm::vec3> p;
  for (int i = 0; i < 8; ++i) p.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  addMesh(p, {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5},
          material);
}

void icosphere(int subdivisions, float radius, bool inward, std::vector<glm::vec3>& positions,
               std::vector<uint32_t>& indices) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
               {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
             3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (auto& p : positions) p = glm::normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      if (auto it = midpoints.find(key); it != midpoints.end()) return it->second;
      positions.push_back(glm::normalize(positions[a] + positions[b]));
      return midpoints[key] = uint32_t(positions.size() - 1);
    };
    std::vector<uint32_t> next;
    for (size_t i = 0; i < indices.size(); i += 3) {
      uint32_t a = indices[i], b = indices[i + 1], c = indices[i + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    indices = next;
  }
  for (auto& p : positions) p *= radius;
  if (inward)
    for (size_t i = 0; i < indices.size(); i += 3) std::swap(indices[i + 1], indices[i + 2]);
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

nlohmann::json transformed(nlohmann::json doc, glm::vec3 translation, double scale) {
  int sceneIndex = doc.value("scene", 0);
  nlohmann::json roots = doc["scenes"][sceneIndex]["nodes"];
  doc["nodes"].push_back({{"translation", {translation.x, translation.y, translation.z}},
                          {"scale", {scale, scale, scale}},
                          {"children", roots}});
  doc["scenes"][sceneIndex]["nodes"] = {doc["nodes"].size() - 1};
  if (doc.contains("extensions") && doc["extensions"].contains("KHR_lights_punctual"))
    for (nlohmann::json& light : doc["extensions"]["KHR_lights_punctual"]["lights"])
      if (light["type"] != "directional") light["intensity"] = light.value("intensity", 1.0) * scale * scale;
  return doc;
}

}  // namespace manylight::test
