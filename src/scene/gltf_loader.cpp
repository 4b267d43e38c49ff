#include "scene/gltf_loader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "scene/mesh_compression.h"

namespace manylight {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// Elements one accessor may have: far beyond any scene a device can hold (2^28 vec3 positions are 3 GiB),
// small enough that no size computed from it wraps.
constexpr size_t kMaxAccessorElements = size_t(1) << 28;
// Positions farther from the origin than this are refused: single-precision rays (and the BVH builder's
// box arithmetic) overflow long before float's 3.4e38.
constexpr double kMaxCoordinate = 1e30;
// Light intensities and emission strengths above this are refused: the shaders multiply them by areas,
// pi and 1 / probabilities (light paths' flux), which must stay within single precision.
constexpr float kMaxRadiometric = 1e20f;

const std::set<std::string> kSupportedExtensions = {"KHR_lights_punctual", "KHR_materials_emissive_strength",
                                                    "KHR_materials_specular", "KHR_materials_anisotropy",
                                                    "KHR_materials_transmission", "KHR_materials_ior",
                                                    "KHR_materials_volume",
                                                    "KHR_texture_transform", "KHR_mesh_quantization",
                                                    "KHR_draco_mesh_compression", "EXT_meshopt_compression"};

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Finds where a JSON document stops parsing, as a JSON pointer: nlohmann's exception only gives a byte
// offset, and a number that overflows to infinity (a non-finite factor) should name its element.
class ErrorLocator : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::string pointer;  // set when the parse failed

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(false); }
  bool key(string_t& k) override {
    frames_.back().key = k;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    for (size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      // The innermost array's failing element has not been counted yet; outer ones hold the open child.
      pointer += "/" + (f.array ? std::to_string(i + 1 == frames_.size() ? f.count : f.count - 1) : f.key);
    }
    return false;
  }

 private:
  struct Frame {
    bool array;
    size_t count = 0;
    std::string key;
  };
  bool value() {
    if (!frames_.empty() && frames_.back().array) frames_.back().count++;
    return true;
  }
  bool open(bool array) {
    value();
    frames_.push_back({array});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }
  std::vector<Frame> frames_;
};

uint32_t packRgba8(const uint8_t* c) { return c[0] | (c[1] << 8) | (c[2] << 16) | (uint32_t(c[3]) << 24); }

class GltfLoader {
 public:
  // `bytes` is the file's content; `path` names it in messages and is where relative URIs resolve.
  GltfLoader(const std::string& path, std::string bytes, const SceneLoadOptions& options)
      : path_(path), bytes_(std::move(bytes)), options_(options) {}

  Scene load() {
    scene_.path = path_.string();
    scene_.name = path_.filename().string();
    readDocument();
    checkDocument();
    loadModel();
    convertMaterials();
    convertNodes();
    finish();
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& pointer, const std::string& message) const {
    // A file-level problem (bad JSON, a .glb header) has no element: then the message follows the file.
    throw SceneError(path_.string() + ": " + (pointer.empty() ? "" : pointer + ": ") + message);
  }

  // A .glb by its name or its magic (a .gltf that starts with "glTF" is not JSON).
  bool isBinary() const {
    std::string ext = path_.extension().string();
    for (char& c : ext) c = char(tolower(c));
    return ext == ".glb" || (bytes_.size() >= 4 && bytes_.compare(0, 4, "glTF") == 0);
  }

  // The JSON document, from the text file or the first chunk of a .glb.
  void readDocument() {
    const std::string& bytes = bytes_;
    std::string text = bytes;
    if (isBinary()) {
      uint32_t header[5] = {};
      if (bytes.size() < sizeof(header)) fail("", "truncated .glb header");
      memcpy(header, bytes.data(), sizeof(header));
      if (header[0] != 0x46546C67u) fail("", "not a .glb file (bad magic)");
      if (header[1] != 2) fail("", "unsupported .glb version " + std::to_string(header[1]));
      if (header[4] != 0x4E4F534Au || sizeof(header) + header[3] > bytes.size()) fail("", "bad .glb JSON chunk");
      text = bytes.substr(sizeof(header), header[3]);
    }
    try {
      doc_ = json::parse(text);
    } catch (const json::exception& e) {
      ErrorLocator locator;
      json::sax_parse(text, &locator);
      // nlohmann reports a number beyond double range (1e999) as out_of_range 406, syntax as parse_error.
      bool overflow = dynamic_cast<const json::out_of_range*>(&e) != nullptr && e.id == 406;
      fail(locator.pointer, std::string(overflow ? "a number beyond double range (every factor must be finite): "
                                                 : "not valid JSON: ") + e.what());
    }
    if (!doc_.is_object()) fail("", "the document is not a JSON object");
    prepareMeshopt();
    prepareDraco();
  }

  // A Draco-compressed primitive's indices accessor usually has no bufferView (the decoded mesh holds
  // the triangles), which tinygltf refuses: it is dropped from what tinygltf reads (addPrimitive takes
  // the decoded triangles).
  void prepareDraco() {
    if (!doc_.contains("meshes") || !doc_["meshes"].is_array()) return;
    for (json& mesh : doc_["meshes"]) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (json& prim : mesh["primitives"])
        if (prim.is_object() && prim.contains("indices") && prim.value("extensions", json::object()).contains("KHR_draco_mesh_compression")) {
          prim.erase("indices");
          documentRewritten_ = true;
        }
    }
  }

  // ---- EXT_meshopt_compression -------------------------------------------------------------------

  struct MeshoptView {
    size_t view = 0;
    int buffer = 0;  // where the compressed bytes are
    size_t byteOffset = 0, byteLength = 0;
    MeshoptStream stream;
  };

  // Reads every compressed bufferView's extension, and gives each fallback buffer without data
  // (gltfpack writes it with no uri) a one-byte stand-in, so that tinygltf loads the file;
  // decodeMeshoptViews() replaces the views' data once it has.
  void prepareMeshopt() {
    forEachElement("bufferViews", [&](const json& v, const std::string& viewAt) {
      if (!v.contains("extensions") || !v["extensions"].is_object() || !v["extensions"].contains("EXT_meshopt_compression")) return;
      const std::string at = viewAt + "/extensions/EXT_meshopt_compression";
      const json& e = v["extensions"]["EXT_meshopt_compression"];
      if (!e.is_object()) fail(at, "must be an object");
      checkReference(e, "buffer", at, "buffers", true);
      checkInteger(e, "byteOffset", at, 0, INT64_MAX);
      checkInteger(e, "byteLength", at, 1, INT64_MAX, true);
      checkInteger(e, "byteStride", at, 1, 256, true);
      checkInteger(e, "count", at, 1, int64_t(std::min(kMaxAccessorElements, options_.maxAccessorElements)), true);
      MeshoptView m;
      m.view = std::stoul(viewAt.substr(viewAt.rfind('/') + 1));
      m.buffer = e["buffer"].get<int>();
      m.byteOffset = e.value("byteOffset", size_t(0));
      m.byteLength = e["byteLength"].get<size_t>();
      m.stream.stride = e["byteStride"].get<size_t>();
      m.stream.count = e["count"].get<size_t>();
      if (!e.contains("mode") || !e["mode"].is_string() || !parseMeshoptMode(e["mode"].get<std::string>(), m.stream.mode))
        fail(at + "/mode", "must be ATTRIBUTES, TRIANGLES or INDICES");
      if (e.contains("filter") && (!e["filter"].is_string() || !parseMeshoptFilter(e["filter"].get<std::string>(), m.stream.filter)))
        fail(at + "/filter", "must be NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
      meshoptViews_.push_back(m);
    });
    if (meshoptViews_.empty()) return;
    json& buffers = doc_["buffers"];
    for (json& b : buffers)
      if (b.is_object() && !b.contains("uri") && b.value("extensions", json::object()).value("EXT_meshopt_compression", json::object()).value("fallback", false)) {
        b["uri"] = "data:application/octet-stream;base64,AA==";
        b["byteLength"] = 1;
        documentRewritten_ = true;
      }
  }

  // Replaces each compressed view's data by its decoding, in a buffer of its own.
  void decodeMeshoptViews() {
    for (const MeshoptView& m : meshoptViews_) {
      const std::string at = "/bufferViews/" + std::to_string(m.view) + "/extensions/EXT_meshopt_compression";
      const tinygltf::Buffer& source = model_.buffers[m.buffer];
      if (!fitsWithin(m.byteOffset, m.byteLength, source.data.size()))
        fail(at, "byteOffset " + std::to_string(m.byteOffset) + " + byteLength " + std::to_string(m.byteLength) +
                     " exceeds buffer " + std::to_string(m.buffer) + " of " + std::to_string(source.data.size()) + " bytes");
      tinygltf::Buffer decoded;
      try {
        decoded.data = decodeMeshopt(m.stream, source.data.data() + m.byteOffset, m.byteLength);
      } catch (const CompressionError& e) {
        fail(at, e.what());
      }
      model_.buffers.push_back(std::move(decoded));
      tinygltf::BufferView& view = model_.bufferViews[m.view];
      view.buffer = int(model_.buffers.size() - 1);
      view.byteOffset = 0;
      view.byteLength = m.stream.count * m.stream.stride;
      if (m.stream.mode == MeshoptStream::Mode::Attributes) view.byteStride = m.stream.stride;
    }
  }

  // What tinygltf parses: the file, or (where prepareMeshopt changed the document) the changed document
  // in the file's container, a .glb keeping its BIN chunk.
  std::string documentForTinygltf() const {
    if (!documentRewritten_) return bytes_;
    std::string text = doc_.dump();
    if (!isBinary()) return text;
    while (text.size() % 4) text += ' ';
    uint32_t oldJsonLength = 0;
    memcpy(&oldJsonLength, bytes_.data() + 12, 4);
    const std::string rest = bytes_.substr(std::min(bytes_.size(), size_t(20) + oldJsonLength));
    const uint32_t header[5] = {0x46546C67u, 2, uint32_t(20 + text.size() + rest.size()), uint32_t(text.size()), 0x4E4F534Au};
    return std::string(reinterpret_cast<const char*>(header), sizeof header) + text + rest;
  }

  const json& array(const char* name) const {
    static const json empty = json::array();
    auto it = doc_.find(name);
    return it != doc_.end() && it->is_array() ? *it : empty;
  }

  // What tinygltf reports without saying where: required extensions, files behind URIs, the node graph.
  void checkDocument() {
    const json& asset = doc_.value("asset", json::object());
    const json version = asset.is_object() ? asset.value("version", json()) : json();
    if (!version.is_string()) fail("/asset/version", "glTF version " + version.dump() + " is not a string \"2.x\"");
    if (version.get<std::string>().rfind("2.", 0) != 0)
      fail("/asset/version", "glTF version '" + version.get<std::string>() + "' is not 2.x");
    const json& required = array("extensionsRequired");
    for (size_t i = 0; i < required.size(); ++i) {
      std::string name = required[i].is_string() ? required[i].get<std::string>() : "";
      if (!kSupportedExtensions.count(name))
        fail("/extensionsRequired/" + std::to_string(i), "required extension '" + name + "' is not supported");
    }
    checkStructure();
    checkUris("buffers");
    checkUris("images");
    checkBufferSizes();
    checkNodeGraph();
  }

  // ---- the structure tinygltf checks without saying where (or does not check) ------------------

  // Calls fn(element, pointer) for each element of a top-level array, which must hold objects.
  template <class Fn>
  void forEachElement(const char* name, Fn&& fn) const {
    const json& items = array(name);
    for (size_t i = 0; i < items.size(); ++i) {
      std::string at = std::string("/") + name + "/" + std::to_string(i);
      if (!items[i].is_object()) fail(at, "must be an object");
      fn(items[i], at);
    }
  }

  // element[key], when present (or when required), must be an integer in [lo, hi].
  void checkInteger(const json& element, const char* key, const std::string& at, int64_t lo, int64_t hi,
                    bool required = false) const {
    auto it = element.find(key);
    if (it == element.end()) {
      if (required) fail(at, std::string("'") + key + "' is missing");
      return;
    }
    std::string where = at + "/" + key;
    if (!it->is_number_integer()) fail(where, "must be an integer");
    if (it->is_number_unsigned() ? it->get<uint64_t>() > uint64_t(hi) : (it->get<int64_t>() < lo || it->get<int64_t>() > hi))
      fail(where, it->dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }

  // element[key], when present, must index the top-level array `target`.
  void checkReference(const json& element, const char* key, const std::string& at, const char* target,
                      bool required = false) const {
    if (!element.contains(key) && !required) return;
    checkInteger(element, key, at, 0, INT64_MAX, required);
    const size_t count = array(target).size();
    if (element[key].get<uint64_t>() >= count)
      fail(at + "/" + key, element[key].dump() + " is out of range (" + std::to_string(count) + " " + target + ")");
  }

  // element[key], when present, must be an array of n finite numbers.
  void checkNumbers(const json& element, const char* key, const std::string& at, size_t n) const {
    auto it = element.find(key);
    if (it == element.end()) return;
    std::string where = at + "/" + key;
    if (!it->is_array() || it->size() != n) fail(where, "must be an array of " + std::to_string(n) + " numbers");
    for (size_t i = 0; i < n; ++i)
      if (!(*it)[i].is_number() || !std::isfinite((*it)[i].get<double>()))
        fail(where + "/" + std::to_string(i), "must be a finite number");
  }

  void checkStructure() {
    for (const char* name : {"accessors", "bufferViews", "buffers", "images", "textures", "samplers", "materials",
                             "meshes", "nodes", "scenes", "cameras"})
      if (doc_.contains(name) && !doc_[name].is_array()) fail(std::string("/") + name, "must be an array");
    checkReference(doc_, "scene", "", "scenes");
    forEachElement("accessors", [&](const json& a, const std::string& at) {
      checkReference(a, "bufferView", at, "bufferViews");
      checkInteger(a, "byteOffset", at, 0, INT64_MAX);
      static const std::set<int64_t> kComponentTypes = {5120, 5121, 5122, 5123, 5125, 5126};
      checkInteger(a, "componentType", at, 5120, 5126, true);
      if (!kComponentTypes.count(a["componentType"].get<int64_t>()))
        fail(at + "/componentType", a["componentType"].dump() + " is not a glTF component type");
      checkInteger(a, "count", at, 1, INT64_MAX, true);  // the element limit: viewAccessor, on use
      static const std::set<std::string> kTypes = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
      if (!a.contains("type") || !a["type"].is_string() || !kTypes.count(a["type"].get<std::string>()))
        fail(at + "/type", "must be one of SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3, MAT4");
    });
    forEachElement("bufferViews", [&](const json& v, const std::string& at) {
      checkReference(v, "buffer", at, "buffers", true);
      checkInteger(v, "byteOffset", at, 0, INT64_MAX);
      checkInteger(v, "byteLength", at, 1, INT64_MAX, true);
      checkInteger(v, "byteStride", at, 4, 252);
      if (v.contains("byteStride") && v["byteStride"].get<int64_t>() % 4)
        fail(at + "/byteStride", "must be a multiple of 4");
    });
    forEachElement("buffers", [&](const json& b, const std::string& at) {
      checkInteger(b, "byteLength", at, 1, INT64_MAX, true);
      if (b.contains("uri") && !b["uri"].is_string()) fail(at + "/uri", "must be a string");
    });
    forEachElement("images", [&](const json& image, const std::string& at) {
      if (image.contains("uri") && !image["uri"].is_string()) fail(at + "/uri", "must be a string");
      checkReference(image, "bufferView", at, "bufferViews");
      if (!image.contains("uri") && !image.contains("bufferView")) fail(at, "has neither a uri nor a bufferView");
    });
    forEachElement("textures", [&](const json& t, const std::string& at) {
      checkReference(t, "source", at, "images");
      checkReference(t, "sampler", at, "samplers");
    });
    forEachElement("meshes", [&](const json& mesh, const std::string& at) {
      if (!mesh.contains("primitives") || !mesh["primitives"].is_array() || mesh["primitives"].empty())
        fail(at + "/primitives", "must be a non-empty array");
      for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
        const json& prim = mesh["primitives"][p];
        std::string primAt = at + "/primitives/" + std::to_string(p);
        if (!prim.is_object()) fail(primAt, "must be an object");
        if (!prim.contains("attributes") || !prim["attributes"].is_object())
          fail(primAt + "/attributes", "must be an object");
        for (auto& [name, value] : prim["attributes"].items()) {
          (void)value;
          checkReference(prim["attributes"], name.c_str(), primAt + "/attributes", "accessors");
        }
        checkReference(prim, "indices", primAt, "accessors");
        checkReference(prim, "material", primAt, "materials");
        checkInteger(prim, "mode", primAt, 0, 6);
      }
    });
    forEachElement("nodes", [&](const json& node, const std::string& at) {
      if (node.contains("children") && !node["children"].is_array()) fail(at + "/children", "must be an array");
      checkReference(node, "mesh", at, "meshes");
      checkReference(node, "camera", at, "cameras");
      checkNumbers(node, "matrix", at, 16);
      checkNumbers(node, "translation", at, 3);
      checkNumbers(node, "rotation", at, 4);
      checkNumbers(node, "scale", at, 3);
      if (node.contains("rotation")) {
        const json& q = node["rotation"];
        double norm = std::sqrt(q[0].get<double>() * q[0].get<double>() + q[1].get<double>() * q[1].get<double>() +
                                q[2].get<double>() * q[2].get<double>() + q[3].get<double>() * q[3].get<double>());
        if (!(std::abs(norm - 1) < 1e-3)) fail(at + "/rotation", "must be a unit quaternion (its length is " + std::to_string(norm) + ")");
      }
    });
    forEachElement("scenes", [&](const json& scene, const std::string& at) {
      if (!scene.contains("nodes")) return;
      if (!scene["nodes"].is_array()) fail(at + "/nodes", "must be an array");
      for (size_t r = 0; r < scene["nodes"].size(); ++r) {
        const json& root = scene["nodes"][r];
        if (!root.is_number_integer() || root.get<int64_t>() < 0 || root.get<uint64_t>() >= array("nodes").size())
          fail(at + "/nodes/" + std::to_string(r), "node index out of range (" + std::to_string(array("nodes").size()) + " nodes)");
      }
    });
    forEachElement("cameras", [&](const json& camera, const std::string& at) {
      std::string type = camera.contains("type") && camera["type"].is_string() ? camera["type"].get<std::string>() : "";
      if (type != "perspective" && type != "orthographic") fail(at + "/type", "must be 'perspective' or 'orthographic'");
      if (type == "perspective" && (!camera.contains("perspective") || !camera["perspective"].is_object()))
        fail(at + "/perspective", "is missing");
    });
  }

  // Base64 payload -> decoded size, or SIZE_MAX when it is not base64.
  static size_t base64DecodedSize(const std::string& payload) {
    size_t n = payload.size(), padding = 0;
    while (padding < 2 && n > padding && payload[n - 1 - padding] == '=') ++padding;
    for (size_t i = 0; i + padding < n; ++i)
      if (!isalnum(uchar(payload[i])) && payload[i] != '+' && payload[i] != '/') return SIZE_MAX;
    if (n % 4) return SIZE_MAX;
    return n / 4 * 3 - padding;
  }

  // Each buffer's data (data URI, file, or the .glb's BIN chunk) must hold the byteLength it declares.
  void checkBufferSizes() {
    forEachElement("buffers", [&](const json& b, const std::string& at) {
      const size_t declared = b["byteLength"].get<size_t>();
      size_t actual = 0;
      std::string what;
      if (!b.contains("uri")) {
        if (!isBinary() || at != "/buffers/0") fail(at + "/uri", "is missing (only a .glb's first buffer may have none)");
        actual = binChunkBytes();
        what = "the .glb's BIN chunk";
      } else if (std::string uri = b["uri"]; uri.rfind("data:", 0) == 0) {
        size_t comma = uri.find(',');
        if (comma == std::string::npos || uri.compare(comma - 7, 7, ";base64") != 0)
          fail(at + "/uri", "a data URI must be base64-encoded");
        actual = base64DecodedSize(uri.substr(comma + 1));
        if (actual == SIZE_MAX) fail(at + "/uri", "the data URI is not valid base64");
        what = "its data URI";
      } else {
        std::error_code ec;
        actual = fs::file_size(path_.parent_path() / uri, ec);
        what = "'" + uri + "'";
      }
      if (actual < declared)
        fail(at + "/byteLength", std::to_string(declared) + " bytes declared, " + what + " has " + std::to_string(actual));
    });
  }

  // The BIN chunk's length (0 when there is none) of a .glb whose header readDocument has checked.
  size_t binChunkBytes() const {
    uint32_t jsonLength = 0;
    memcpy(&jsonLength, bytes_.data() + 12, 4);
    size_t at = 20 + size_t(jsonLength);
    if (bytes_.size() < at + 8) return 0;
    uint32_t header[2];
    memcpy(header, bytes_.data() + at, 8);
    return header[1] == 0x004E4942u ? std::min<size_t>(header[0], bytes_.size() - at - 8) : 0;
  }

  // %XX escapes decoded, as the URI reference is resolved (tinygltf reads "%2e%2e/x" as "../x").
  static std::string percentDecoded(const std::string& uri) {
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
      if (uri[i] == '%' && i + 2 < uri.size() && isxdigit(uchar(uri[i + 1])) && isxdigit(uchar(uri[i + 2]))) {
        out += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
        i += 2;
      } else {
        out += uri[i];
      }
    }
    return out;
  }
  static unsigned char uchar(char c) { return static_cast<unsigned char>(c); }

  // A relative path that stays inside the scene's folder: no scheme, no root, no ".." that climbs out.
  static bool staysInsideFolder(const std::string& uri) {
    size_t colon = uri.find(':'), slash = uri.find('/');
    if (colon != std::string::npos && (slash == std::string::npos || colon < slash)) return false;  // a scheme, C:
    fs::path p = fs::path(uri).lexically_normal();
    if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) return false;
    return p.empty() || *p.begin() != "..";
  }

  void checkUris(const char* kind) {
    const json& items = array(kind);
    for (size_t i = 0; i < items.size(); ++i) {
      if (!items[i].is_object() || !items[i].contains("uri") || !items[i]["uri"].is_string()) continue;
      std::string uri = items[i]["uri"];
      if (uri.rfind("data:", 0) == 0) continue;
      std::string at = std::string("/") + kind + "/" + std::to_string(i) + "/uri";
      if (!options_.allowOutsideFiles && !(staysInsideFolder(uri) && staysInsideFolder(percentDecoded(uri))))
        fail(at, "'" + uri + "' leaves the scene's folder (absolute, '..' or a scheme); --allow-outside-files permits it");
      fs::path file = path_.parent_path() / uri;
      std::error_code ec;  // a name the file system refuses (too long) is as missing as an absent file
      if (!fs::is_regular_file(file, ec)) fail(at, "file not found: " + file.string());
    }
  }

  // glTF nodes form strict trees (specification 3.5.3): no cycles, and no node with two parents, which
  // would also make the scene's size exponential in the file's (40 levels of a node listed twice as a
  // child is 2^40 instances).
  void checkNodeGraph() {
    const json& nodes = array("nodes");
    std::vector<int> state(nodes.size(), 0);  // 0 unvisited, 1 on the current path, 2 done
    std::vector<int64_t> parent(nodes.size(), -1);
    std::function<void(size_t)> visit = [&](size_t n) {
      state[n] = 1;
      const json& children = nodes[n].value("children", json::array());
      for (size_t c = 0; c < children.size(); ++c) {
        std::string where = "/nodes/" + std::to_string(n) + "/children/" + std::to_string(c);
        if (!children[c].is_number_integer() || children[c].get<int64_t>() < 0 ||
            children[c].get<size_t>() >= nodes.size())
          fail(where, "node index out of range (" + std::to_string(nodes.size()) + " nodes)");
        size_t child = children[c];
        if (state[child] == 1) fail(where, "node " + std::to_string(child) + " is its own ancestor (cycle)");
        if (parent[child] >= 0)
          fail(where, "node " + std::to_string(child) + " is already a child of node " + std::to_string(parent[child]) +
                          " (glTF nodes form strict trees)");
        parent[child] = int64_t(n);
        if (state[child] == 0) visit(child);
      }
      state[n] = 2;
    };
    for (size_t n = 0; n < nodes.size(); ++n)
      if (state[n] == 0) visit(n);
    const json& scenes = array("scenes");
    for (size_t s = 0; s < scenes.size(); ++s) {
      const json& roots = scenes[s].is_object() ? scenes[s].value("nodes", json::array()) : json::array();
      for (size_t r = 0; r < roots.size(); ++r)
        if (roots[r].is_number_integer() && roots[r].get<int64_t>() >= 0 && roots[r].get<size_t>() < nodes.size() &&
            parent[roots[r].get<size_t>()] >= 0)
          fail("/scenes/" + std::to_string(s) + "/nodes/" + std::to_string(r),
               "node " + std::to_string(roots[r].get<size_t>()) + " is a root of the scene and a child of node " +
                   std::to_string(parent[roots[r].get<size_t>()]) + " (glTF nodes form strict trees)");
    }
  }

  void loadModel() {
    tinygltf::TinyGLTF reader;
    std::string err, warn;
    const std::string baseDir = path_.parent_path().string();
    const std::string input = documentForTinygltf();
    bool ok = isBinary() ? reader.LoadBinaryFromMemory(&model_, &err, &warn,
                                                       reinterpret_cast<const unsigned char*>(input.data()),
                                                       unsigned(input.size()), baseDir)
                         : reader.LoadASCIIFromString(&model_, &err, &warn, input.data(), unsigned(input.size()),
                                                      baseDir);
    if (!warn.empty()) scene_.warnings.push_back(warn);
    if (!ok) fail(pointerInTinygltfError(err), "glTF parse failed: " + (err.empty() ? std::string("unknown error") : err));
    decodeMeshoptViews();
  }

  // checkDocument catches what tinygltf checks of the structure; what is left is image decoding, which
  // tinygltf reports as "image[N]".
  static std::string pointerInTinygltfError(const std::string& err) {
    size_t at = err.find("image[");
    if (at == std::string::npos) return "";
    size_t end = err.find(']', at);
    std::string index = err.substr(at + 6, end == std::string::npos ? 0 : end - at - 6);
    if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos) return "";
    return "/images/" + index;
  }

  // ---- accessors -------------------------------------------------------------------------------

  struct AccessorView {
    const uint8_t* data = nullptr;  // null: no bufferView, all zeros (glTF 3.6.2.1)
    size_t count = 0, stride = 0, elementBytes = 0;
    int components = 0, componentType = 0;
    bool normalized = false;
    // Sparse substitutions (glTF 3.6.2.3): sparseCount elements, their indices and tightly packed values.
    size_t sparseCount = 0;
    const uint8_t* sparseIndices = nullptr;
    int sparseIndexType = 0;
    const uint8_t* sparseValues = nullptr;
  };

  // The bytes [byteOffset, byteOffset + length) of a bufferView, checked to lie within it and it within
  // its buffer; `at` names what points there.
  const uint8_t* bufferViewBytes(int bufferView, size_t byteOffset, size_t length, const std::string& at) {
    if (bufferView < 0 || size_t(bufferView) >= model_.bufferViews.size())
      fail(at + "/bufferView", "bufferView " + std::to_string(bufferView) + " out of range");
    const tinygltf::BufferView& bv = model_.bufferViews[bufferView];
    std::string bvAt = "/bufferViews/" + std::to_string(bufferView);
    if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size()) fail(bvAt + "/buffer", "buffer out of range");
    const tinygltf::Buffer& buffer = model_.buffers[bv.buffer];
    if (!fitsWithin(bv.byteOffset, bv.byteLength, buffer.data.size()))
      fail(bvAt, "byteOffset " + std::to_string(bv.byteOffset) + " + byteLength " + std::to_string(bv.byteLength) +
                     " exceeds buffer " + std::to_string(bv.buffer) + " of " + std::to_string(buffer.data.size()) + " bytes");
    if (!fitsWithin(byteOffset, length, bv.byteLength))
      fail(at, "byteOffset " + std::to_string(byteOffset) + " + " + std::to_string(length) + " bytes overruns " + bvAt +
                   " (" + std::to_string(bv.byteLength) + " bytes)");
    return buffer.data.data() + bv.byteOffset + byteOffset;
  }

  AccessorView viewAccessor(int index, const std::string& usedAt) {
    if (index < 0 || size_t(index) >= model_.accessors.size())
      fail(usedAt, "accessor " + std::to_string(index) + " out of range (" + std::to_string(model_.accessors.size()) +
                       " accessors)");
    const tinygltf::Accessor& acc = model_.accessors[index];
    std::string at = "/accessors/" + std::to_string(index);
    // Every size below comes from the file: a count or offset near 2^64 must be refused before any
    // arithmetic with it can wrap (and then pass a bounds check it should fail).
    const size_t limit = std::min(kMaxAccessorElements, options_.maxAccessorElements);
    if (acc.count > limit)
      fail(at + "/count", "count " + std::to_string(acc.count) + " exceeds the limit of " + std::to_string(limit) +
                              " elements");
    AccessorView view;
    view.count = acc.count;
    view.components = tinygltf::GetNumComponentsInType(acc.type);
    view.componentType = acc.componentType;
    view.normalized = acc.normalized;
    int componentBytes = tinygltf::GetComponentSizeInBytes(acc.componentType);
    if (view.components <= 0 || componentBytes <= 0) fail(at, "bad type or componentType");
    view.elementBytes = size_t(view.components) * componentBytes;
    if (acc.sparse.isSparse) viewSparse(acc, at, view);
    if (acc.bufferView < 0) return view;
    if (size_t(acc.bufferView) >= model_.bufferViews.size())
      fail(at + "/bufferView", "bufferView " + std::to_string(acc.bufferView) + " out of range");
    const tinygltf::BufferView& bv = model_.bufferViews[acc.bufferView];
    view.stride = bv.byteStride ? bv.byteStride : view.elementBytes;
    if (view.stride < view.elementBytes)
      fail("/bufferViews/" + std::to_string(acc.bufferView) + "/byteStride",
           "byteStride " + std::to_string(view.stride) + " is smaller than the element (" + std::to_string(view.elementBytes) + " bytes)");
    // count <= kMaxAccessorElements and stride <= 252 (tinygltf checks byteStride), so this cannot wrap.
    size_t span = acc.count > 0 ? view.stride * (acc.count - 1) + view.elementBytes : 0;
    view.data = bufferViewBytes(acc.bufferView, acc.byteOffset, span, at);
    return view;
  }

  // The sparse part of an accessor: its indices (unsigned, strictly increasing, each below count) and
  // values, each checked against its bufferView.
  void viewSparse(const tinygltf::Accessor& acc, const std::string& at, AccessorView& view) {
    const std::string sparseAt = at + "/sparse";
    if (acc.sparse.count < 1 || size_t(acc.sparse.count) > view.count)
      fail(sparseAt + "/count", std::to_string(acc.sparse.count) + " is outside [1, the accessor's count " + std::to_string(view.count) + "]");
    const int indexType = acc.sparse.indices.componentType;
    if (indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(sparseAt + "/indices/componentType", "must be an unsigned byte, short or int");
    view.sparseCount = size_t(acc.sparse.count);
    view.sparseIndexType = indexType;
    const size_t indexBytes = size_t(tinygltf::GetComponentSizeInBytes(indexType));
    view.sparseIndices = bufferViewBytes(acc.sparse.indices.bufferView, size_t(std::max(acc.sparse.indices.byteOffset, 0)),
                                         view.sparseCount * indexBytes, sparseAt + "/indices");
    view.sparseValues = bufferViewBytes(acc.sparse.values.bufferView, size_t(std::max(acc.sparse.values.byteOffset, 0)),
                                        view.sparseCount * view.elementBytes, sparseAt + "/values");
    for (size_t k = 0; k < view.sparseCount; ++k) {
      const uint32_t i = readIndex(view.sparseIndices + k * indexBytes, indexType);
      if (i >= view.count || (k > 0 && i <= readIndex(view.sparseIndices + (k - 1) * indexBytes, indexType)))
        fail(sparseAt + "/indices", "index " + std::to_string(i) + " at position " + std::to_string(k) +
                                        " is out of range or not above the one before it (count " + std::to_string(view.count) + ")");
    }
  }

  // Calls fn(i, bytes) for each element an accessor stores: its dense elements in order (none without a
  // bufferView: they are zeros), then its sparse substitutions, which replace theirs.
  template <class Fn>
  static void forEachStored(const AccessorView& v, Fn&& fn) {
    for (size_t i = 0; v.data && i < v.count; ++i) fn(i, v.data + i * v.stride);
    const size_t indexBytes = v.sparseCount ? size_t(tinygltf::GetComponentSizeInBytes(v.sparseIndexType)) : 0;
    for (size_t k = 0; k < v.sparseCount; ++k)
      fn(readIndex(v.sparseIndices + k * indexBytes, v.sparseIndexType), v.sparseValues + k * v.elementBytes);
  }

  // offset + length <= limit, without computing a sum that could wrap.
  static bool fitsWithin(size_t offset, size_t length, size_t limit) { return offset <= limit && length <= limit - offset; }

  static float readComponent(const uint8_t* p, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; memcpy(&f, p, 4); return f; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0f : *p;
      case TINYGLTF_COMPONENT_TYPE_BYTE: { float v = float(int8_t(*p)); return normalized ? std::max(v / 127.0f, -1.0f) : v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; memcpy(&v, p, 2); return normalized ? v / 65535.0f : v; }
      case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0f, -1.0f) : v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; memcpy(&v, p, 4); return float(v); }
    }
    return 0;
  }

  // Reads an attribute as vec4s (missing components 0), checking the count and that values are finite.
  // Integer components are dequantized as KHR_mesh_quantization asks: normalized ones to [0, 1] or
  // [-1, 1], others as their values (a node's scale then maps them to positions).
  std::vector<glm::vec4> readAttribute(int index, const std::string& usedAt, size_t expectedCount, int minComponents) {
    AccessorView v = viewAccessor(index, usedAt);
    if (expectedCount != SIZE_MAX && v.count != expectedCount)
      fail(usedAt, "accessor " + std::to_string(index) + " has " + std::to_string(v.count) + " elements, POSITION has " +
                       std::to_string(expectedCount));
    if (v.components < minComponents) fail(usedAt, "accessor " + std::to_string(index) + " has too few components");
    int componentBytes = tinygltf::GetComponentSizeInBytes(v.componentType);
    std::vector<glm::vec4> out(v.count, glm::vec4(0));
    forEachStored(v, [&](size_t i, const uint8_t* element) {
      for (int c = 0; c < std::min(v.components, 4); ++c) {
        float x = readComponent(element + c * componentBytes, v.componentType, v.normalized);
        if (!std::isfinite(x)) fail("/accessors/" + std::to_string(index), "non-finite value at element " + std::to_string(i));
        out[i][c] = x;
      }
    });
    return out;
  }

  static uint32_t readIndex(const uint8_t* p, int type) {
    uint32_t v = 0;
    memcpy(&v, p, type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT ? 4 : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2 : 1);
    return v;  // little-endian, as glTF buffers are
  }

  std::vector<uint32_t> readIndices(int index, const std::string& usedAt, size_t vertexCount) {
    AccessorView v = viewAccessor(index, usedAt);
    if (v.components != 1 || (v.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                              v.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                              v.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      fail(usedAt, "indices must be scalar unsigned integers");
    std::vector<uint32_t> out(v.count, 0);
    forEachStored(v, [&](size_t i, const uint8_t* element) { out[i] = readIndex(element, v.componentType); });
    for (size_t i = 0; i < out.size(); ++i)
      if (out[i] >= vertexCount)
        fail(usedAt, "index " + std::to_string(out[i]) + " at position " + std::to_string(i) + " is out of range (" +
                         std::to_string(vertexCount) + " vertices)");
    return out;
  }

  // ---- materials -------------------------------------------------------------------------------

  float factor(const json& object, const char* key, float fallback, float lo, float hi, const std::string& at) {
    if (!object.is_object() || !object.contains(key)) return fallback;
    const json& v = object[key];
    if (!v.is_number()) fail(at + "/" + key, "must be a number");
    double x = v.get<double>();
    if (!std::isfinite(x)) fail(at + "/" + key, "non-finite value");
    if (x < lo || x > hi)
      fail(at + "/" + key, std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    if (!std::isfinite(float(x))) fail(at + "/" + key, std::to_string(x) + " is beyond single precision (3.4e38)");
    return float(x);
  }

  template <int N>
  glm::vec<N, float> factors(const json& object, const char* key, glm::vec<N, float> fallback, float lo, float hi,
                             const std::string& at) {
    if (!object.is_object() || !object.contains(key)) return fallback;
    const json& v = object[key];
    if (!v.is_array() || v.size() != N) fail(at + "/" + key, "must be an array of " + std::to_string(N) + " numbers");
    glm::vec<N, float> out;
    for (int i = 0; i < N; ++i) {
      std::string elementAt = at + "/" + key + "/" + std::to_string(i);
      if (!v[i].is_number()) fail(elementAt, "must be a number");
      double x = v[i].get<double>();
      if (!std::isfinite(x)) fail(elementAt, "non-finite value");
      if (x < lo || x > hi) fail(elementAt, std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      out[i] = float(x);
    }
    return out;
  }

  // Our texture (a TextureView) for a glTF textureInfo object: its image, decoded to RGBA8 once, its
  // sampler, its texture coordinate set and KHR_texture_transform.
  uint32_t texture(const json& owner, const char* key, const std::string& at) {
    if (!owner.is_object() || !owner.contains(key)) return gpu::NO_TEXTURE;
    const json& info = owner[key];
    std::string infoAt = at + "/" + key;
    if (!info.is_object() || !info.contains("index") || !info["index"].is_number_integer())
      fail(infoAt + "/index", "missing texture index");
    int64_t t = info["index"];
    if (t < 0 || size_t(t) >= model_.textures.size()) fail(infoAt + "/index", "texture " + std::to_string(t) + " out of range");
    int source = model_.textures[t].source;
    if (source < 0) {  // legal (an extension may supply the image): nothing to sample here
      scene_.warnings.push_back("/textures/" + std::to_string(t) + ": no source image; the texture is ignored");
      return gpu::NO_TEXTURE;
    }
    if (size_t(source) >= model_.images.size())
      fail("/textures/" + std::to_string(t) + "/source",
           "image " + std::to_string(source) + " out of range (" + std::to_string(model_.images.size()) + " images)");
    TextureView view;
    view.image = imageTexture(source);
    view.sampling = samplerBits(model_.textures[t].sampler);
    checkInteger(info, "texCoord", infoAt, 0, INT32_MAX);
    int64_t set = info.value("texCoord", int64_t(0));
    const json& ext = info.value("extensions", json::object());
    if (ext.contains("KHR_texture_transform")) set = applyTextureTransform(ext["KHR_texture_transform"], infoAt + "/extensions/KHR_texture_transform", set, view);
    if (set > 1) noteUnsupported("texture coordinate sets above 1 (TEXCOORD_0 used instead)", infoAt + "/texCoord");
    if (set == 1) view.sampling |= gpu::TEXTURE_TEXCOORD_1;
    auto [it, added] = textureViewIndex_.emplace(view, uint32_t(scene_.textureViews.size()));
    if (added) scene_.textureViews.push_back(view);
    return it->second;
  }

  // KHR_texture_transform's offset, rotation and scale as the rows of view's affine map (uv' = T R S uv,
  // as the extension's example reads them: rotation by r takes (u, v) to (u cos r + v sin r, -u sin r + v cos r));
  // returns the texture coordinate set, which the extension may override.
  int64_t applyTextureTransform(const json& transform, const std::string& at, int64_t set, TextureView& view) {
    const glm::vec2 offset = factors<2>(transform, "offset", glm::vec2(0), -kMaxRadiometric, kMaxRadiometric, at);
    const glm::vec2 scale = factors<2>(transform, "scale", glm::vec2(1), -kMaxRadiometric, kMaxRadiometric, at);
    const float rotation = factor(transform, "rotation", 0, -kMaxRadiometric, kMaxRadiometric, at);
    const float c = std::cos(rotation), s = std::sin(rotation);
    view.transformRow0 = glm::vec3(c * scale.x, s * scale.y, offset.x);
    view.transformRow1 = glm::vec3(-s * scale.x, c * scale.y, offset.y);
    checkInteger(transform, "texCoord", at, 0, INT32_MAX);
    return transform.value("texCoord", set);
  }

  // A glTF sampler's TEXTURE_* bits: wrap modes per axis, and nearest where magFilter asks for it
  // (there are no mipmaps, so minFilter has nothing to choose: a pixel's samples average the texture).
  uint32_t samplerBits(int sampler) const {
    if (sampler < 0) return 0;  // the default sampler: repeat, linear
    const tinygltf::Sampler& s = model_.samplers[sampler];
    auto wrap = [](int mode) {
      return mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? gpu::TEXTURE_WRAP_CLAMP
             : mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? gpu::TEXTURE_WRAP_MIRROR
                                                            : gpu::TEXTURE_WRAP_REPEAT;
    };
    return wrap(s.wrapS) | (wrap(s.wrapT) << gpu::TEXTURE_WRAP_V_SHIFT) |
           (s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? gpu::TEXTURE_NEAREST : 0u);
  }

  // The image's index in Scene::textures, converting it to RGBA8 on first use.
  uint32_t imageTexture(int source) {
    if (auto it = imageTextures_.find(source); it != imageTextures_.end()) return it->second;
    const tinygltf::Image& image = model_.images[source];
    if (image.width <= 0 || image.height <= 0 || image.image.empty())
      fail("/images/" + std::to_string(source), "image could not be decoded");
    SceneTexture tex;
    tex.width = uint32_t(image.width);
    tex.height = uint32_t(image.height);
    int bytesPerComponent = image.bits == 16 ? 2 : 1;
    for (size_t p = 0; p < size_t(image.width) * image.height; ++p) {
      uint8_t rgba[4] = {0, 0, 0, 255};
      for (int c = 0; c < image.component; ++c)  // 16-bit: keep the high byte (little-endian)
        rgba[c] = image.image[(p * image.component + c) * bytesPerComponent + bytesPerComponent - 1];
      if (image.component <= 2) rgba[1] = rgba[2] = rgba[0];  // grey (+ alpha)
      if (image.component == 2) rgba[3] = image.image[(p * 2 + 1) * bytesPerComponent + bytesPerComponent - 1];
      tex.texels.push_back(packRgba8(rgba));
    }
    scene_.textures.push_back(std::move(tex));
    return imageTextures_[source] = uint32_t(scene_.textures.size() - 1);
  }

  // What the file uses that the renderer ignores, each named once with the first element that uses it;
  // finish() reports them in one warning.
  void noteUnsupported(const std::string& what, const std::string& at) { unsupported_.emplace(what, at); }

  // alphaMode OPAQUE (the default) ignores alpha; MASK and BLEND cut the surface out (alpha.glsl).
  void convertAlphaMode(const json& m, const std::string& at, gpu::Material& out) {
    const std::string mode = m.contains("alphaMode") && m["alphaMode"].is_string() ? m["alphaMode"].get<std::string>() : "OPAQUE";
    if (m.contains("alphaMode") && !m["alphaMode"].is_string()) fail(at + "/alphaMode", "must be a string");
    if (mode == "MASK") {
      out.flags |= gpu::MATERIAL_ALPHA_MASK;
      out.alphaCutoff = factor(m, "alphaCutoff", 0.5f, 0, kMaxRadiometric, at);
    } else if (mode == "BLEND") {
      out.flags |= gpu::MATERIAL_ALPHA_BLEND;
    } else if (mode != "OPAQUE") {
      fail(at + "/alphaMode", "'" + mode + "' is not OPAQUE, MASK or BLEND");
    }
  }

  // KHR_materials_transmission, _ior and _volume. The volume's thicknessTexture is for rasterizers, which
  // have no second surface to reach: a ray tracer meets the real one, so only thicknessFactor > 0 (a
  // closed volume, not a thin sheet) counts.
  void convertGlass(const json& ext, const std::string& extAt, gpu::Material& out) {
    if (ext.contains("KHR_materials_ior")) {
      const std::string iAt = extAt + "KHR_materials_ior";
      out.ior = factor(ext["KHR_materials_ior"], "ior", 1.5f, 1, 10, iAt);
    }
    if (ext.contains("KHR_materials_transmission")) {
      const json& t = ext["KHR_materials_transmission"];
      const std::string tAt = extAt + "KHR_materials_transmission";
      out.transmission = factor(t, "transmissionFactor", 0, 0, 1, tAt);
      out.transmissionTexture = texture(t, "transmissionTexture", tAt);
    }
    if (ext.contains("KHR_materials_volume")) {
      const json& v = ext["KHR_materials_volume"];
      const std::string vAt = extAt + "KHR_materials_volume";
      if (factor(v, "thicknessFactor", 0, 0, kMaxCoordinate, vAt) > 0) out.flags &= ~gpu::MATERIAL_THIN_WALLED;
      const glm::vec3 color = factors<3>(v, "attenuationColor", glm::vec3(1), 0, 1, vAt);
      const float distance = factor(v, "attenuationDistance", INFINITY, 0, INFINITY, vAt);
      if (!(distance > 0)) fail(vAt + "/attenuationDistance", "must be > 0");
      // A channel of colour 0 absorbs everything: a coefficient far beyond any scene's 1 / size.
      for (int c = 0; c < 3; ++c)
        out.attenuation[c] = std::isinf(distance) ? 0 : color[c] > 0 ? -std::log(color[c]) / distance : 1e30f;
    }
  }

  void convertMaterials() {
    const json& materials = array("materials");
    for (size_t i = 0; i < materials.size(); ++i) {
      const json& m = materials[i];
      std::string at = "/materials/" + std::to_string(i);
      gpu::Material out = defaultMaterial();
      const json& pbr = m.value("pbrMetallicRoughness", json::object());
      std::string pbrAt = at + "/pbrMetallicRoughness";
      out.baseColorFactor = factors<4>(pbr, "baseColorFactor", glm::vec4(1), 0, 1, pbrAt);
      out.metallic = factor(pbr, "metallicFactor", 1, 0, 1, pbrAt);
      out.roughness = factor(pbr, "roughnessFactor", 1, 0, 1, pbrAt);
      out.baseColorTexture = texture(pbr, "baseColorTexture", pbrAt);
      out.metallicRoughnessTexture = texture(pbr, "metallicRoughnessTexture", pbrAt);
      out.emission = factors<3>(m, "emissiveFactor", glm::vec3(0), 0, 1, at);
      out.emissiveTexture = texture(m, "emissiveTexture", at);
      if (m.value("doubleSided", false)) out.flags |= gpu::MATERIAL_DOUBLE_SIDED;
      out.normalTexture = texture(m, "normalTexture", at);
      if (out.normalTexture != gpu::NO_TEXTURE)
        out.normalScale = factor(m["normalTexture"], "scale", 1, -kMaxRadiometric, kMaxRadiometric, at + "/normalTexture");
      convertAlphaMode(m, at, out);

      const json& ext = m.value("extensions", json::object());
      std::string extAt = at + "/extensions/";
      if (ext.contains("KHR_materials_emissive_strength"))
        out.emission *= factor(ext["KHR_materials_emissive_strength"], "emissiveStrength", 1, 0, kMaxRadiometric,
                               extAt + "KHR_materials_emissive_strength");
      if (ext.contains("KHR_materials_specular")) {
        const json& s = ext["KHR_materials_specular"];
        std::string sAt = extAt + "KHR_materials_specular";
        out.specularFactor = factor(s, "specularFactor", 1, 0, 1, sAt);
        out.specularColor = factors<3>(s, "specularColorFactor", glm::vec3(1), 0, INFINITY, sAt);
        out.specularTexture = texture(s, "specularTexture", sAt);
        out.specularColorTexture = texture(s, "specularColorTexture", sAt);
      }
      if (ext.contains("KHR_materials_anisotropy")) {
        const json& a = ext["KHR_materials_anisotropy"];
        std::string aAt = extAt + "KHR_materials_anisotropy";
        out.anisotropyStrength = factor(a, "anisotropyStrength", 0, 0, 1, aAt);
        out.anisotropyRotation = factor(a, "anisotropyRotation", 0, -INFINITY, INFINITY, aAt);
        out.anisotropyTexture = texture(a, "anisotropyTexture", aAt);
      }
      convertGlass(ext, extAt, out);
      scene_.materials.push_back(out);
    }
    defaultMaterialIndex_ = uint32_t(scene_.materials.size());
    scene_.materials.push_back(defaultMaterial());  // for primitives without a material
  }

  // ---- nodes -----------------------------------------------------------------------------------

  // Node transforms are composed in double precision: a mesh under a node translated by 1e5 keeps its
  // centimetres until finish() moves the whole scene next to the origin (see rebaseToOrigin).
  static glm::dmat4 localTransform(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());
    glm::dmat4 m(1);
    if (node.translation.size() == 3) m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4)
      m *= glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    if (node.scale.size() == 3) m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
  }

  void convertNodes() {
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
      if (size_t(s) >= model_.scenes.size()) fail("/scene", "scene " + std::to_string(s) + " out of range");
      for (size_t i = 0; i < model_.scenes[s].nodes.size(); ++i) {
        int n = model_.scenes[s].nodes[i];
        if (n < 0 || size_t(n) >= model_.nodes.size())
          fail("/scenes/" + std::to_string(s) + "/nodes/" + std::to_string(i), "node out of range");
        roots.push_back(n);
      }
    } else {  // no scene: every node that is nobody's child
      std::vector<bool> isChild(model_.nodes.size());
      for (auto& n : model_.nodes)
        for (int c : n.children) isChild[c] = true;
      for (size_t n = 0; n < model_.nodes.size(); ++n)
        if (!isChild[n]) roots.push_back(int(n));
    }
    for (int root : roots) visitNode(root, glm::dmat4(1));
    if (options_.camera >= 0 && !scene_.camera.fromFile)
      throw SceneError(path_.string() + ": camera " + std::to_string(options_.camera) + " is not used by any node of the scene (" +
                       std::to_string(model_.cameras.size()) + " cameras)");
  }

  void visitNode(int index, const glm::dmat4& parent) {
    const tinygltf::Node& node = model_.nodes[index];
    glm::dmat4 world = parent * localTransform(node);
    std::string at = "/nodes/" + std::to_string(index);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model_.meshes.size()) fail(at + "/mesh", "mesh out of range");
      const tinygltf::Mesh& mesh = model_.meshes[node.mesh];
      meshNodes_++;
      for (size_t p = 0; p < mesh.primitives.size(); ++p)
        addPrimitive(mesh.primitives[p], "/meshes/" + std::to_string(node.mesh) + "/primitives/" + std::to_string(p), at,
                     world);
    }
    if (node.camera >= 0) addCamera(node.camera, at + "/camera", world);
    if (auto ext = node.extensions.find("KHR_lights_punctual"); ext != node.extensions.end())
      addLight(ext->second.Get("light"), at + "/extensions/KHR_lights_punctual/light", world);
    for (int child : node.children) visitNode(child, world);
  }

  // Triangle corner indices for a primitive's mode; empty for points and lines.
  std::vector<uint32_t> triangleList(const tinygltf::Primitive& prim, const std::string& at, size_t vertexCount) {
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      idx = readIndices(prim.indices, at + "/indices", vertexCount);
    } else {
      idx.resize(vertexCount);
      for (size_t i = 0; i < vertexCount; ++i) idx[i] = uint32_t(i);
    }
    std::vector<uint32_t> tris;
    switch (prim.mode) {
      case TINYGLTF_MODE_TRIANGLES:
        if (idx.size() % 3) fail(at, "triangle list with " + std::to_string(idx.size()) + " indices (not a multiple of 3)");
        return idx;
      case TINYGLTF_MODE_TRIANGLE_STRIP:
        for (size_t i = 2; i < idx.size(); ++i) {
          bool even = (i % 2) == 0;  // keep the winding of every other triangle
          tris.insert(tris.end(), {idx[even ? i - 2 : i - 1], idx[even ? i - 1 : i - 2], idx[i]});
        }
        return tris;
      case TINYGLTF_MODE_TRIANGLE_FAN:
        for (size_t i = 2; i < idx.size(); ++i) tris.insert(tris.end(), {idx[0], idx[i - 1], idx[i]});
        return tris;
      default:
        scene_.warnings.push_back(at + ": points and lines are not rendered; skipped");
        return {};
    }
  }

  // Attributes the renderer has no use for: skinning, further texture coordinate and colour sets, and
  // morph targets (the mesh renders in its rest pose).
  void noteUnsupportedAttributes(const tinygltf::Primitive& prim, const std::string& at) {
    for (const auto& [name, accessor] : prim.attributes) {
      (void)accessor;
      const std::string where = at + "/attributes/" + name;
      if (name.rfind("JOINTS_", 0) == 0 || name.rfind("WEIGHTS_", 0) == 0) noteUnsupported("skinning (the rest pose is rendered)", where);
      else if (name.rfind("TEXCOORD_", 0) == 0 && name != "TEXCOORD_0" && name != "TEXCOORD_1") noteUnsupported("texture coordinate sets above 1", where);
      else if (name.rfind("COLOR_", 0) == 0 && name != "COLOR_0") noteUnsupported("vertex colour sets above 0", where);
    }
    if (!prim.targets.empty()) noteUnsupported("morph targets (the base mesh is rendered)", at + "/targets");
  }

  int attribute(const tinygltf::Primitive& prim, const char* name) const {
    auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  }

  // A primitive's vertex attributes (as vec4s, missing components 0) and its triangle list, read from
  // accessors or decoded from Draco.
  struct PrimitiveData {
    std::vector<glm::vec4> positions, normals, uvs, uvs1, colors, tangents;
    std::vector<uint32_t> corners;
  };

  PrimitiveData readPrimitive(const tinygltf::Primitive& prim, const std::string& at) {
    PrimitiveData d;
    int positionAccessor = attribute(prim, "POSITION");
    if (positionAccessor < 0) fail(at + "/attributes", "no POSITION attribute");
    d.positions = readAttribute(positionAccessor, at + "/attributes/POSITION", SIZE_MAX, 3);
    size_t n = d.positions.size();
    if (int a = attribute(prim, "NORMAL"); a >= 0) d.normals = readAttribute(a, at + "/attributes/NORMAL", n, 3);
    if (int a = attribute(prim, "TEXCOORD_0"); a >= 0) d.uvs = readAttribute(a, at + "/attributes/TEXCOORD_0", n, 2);
    if (int a = attribute(prim, "TEXCOORD_1"); a >= 0) d.uvs1 = readAttribute(a, at + "/attributes/TEXCOORD_1", n, 2);
    if (int a = attribute(prim, "TANGENT"); a >= 0) d.tangents = readAttribute(a, at + "/attributes/TANGENT", n, 4);
    if (int a = attribute(prim, "COLOR_0"); a >= 0) {
      d.colors = readAttribute(a, at + "/attributes/COLOR_0", n, 3);
      if (model_.accessors[a].type == TINYGLTF_TYPE_VEC3)
        for (glm::vec4& c : d.colors) c.w = 1;
    }
    d.corners = triangleList(prim, at, n);
    return d;
  }

  // KHR_draco_mesh_compression: the attributes its `attributes` object maps, decoded from its bufferView
  // (the primitive's accessors only give counts and types, which the decoded mesh replaces).
  PrimitiveData decodeDracoPrimitive(const tinygltf::Primitive& prim, const tinygltf::Value& ext, const std::string& at) {
    const std::string extAt = at + "/extensions/KHR_draco_mesh_compression";
    const tinygltf::Value& view = ext.Get("bufferView");
    if (!view.IsInt() || view.Get<int>() < 0 || size_t(view.Get<int>()) >= model_.bufferViews.size())
      fail(extAt + "/bufferView", "missing or out of range (" + std::to_string(model_.bufferViews.size()) + " bufferViews)");
    const tinygltf::Value& ids = ext.Get("attributes");
    if (!ids.IsObject()) fail(extAt + "/attributes", "must be an object");
    std::map<std::string, int> attributeIds;
    for (const std::string& name : ids.Keys()) {
      if (!ids.Get(name).IsInt()) fail(extAt + "/attributes/" + name, "must be an integer");
      attributeIds[name] = ids.Get(name).Get<int>();
    }
    if (!attributeIds.count("POSITION")) fail(extAt + "/attributes", "no POSITION attribute");
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP)
      fail(at + "/mode", "a Draco-compressed primitive must be triangles");
    const int bufferView = view.Get<int>();
    const uint8_t* bytes = bufferViewBytes(bufferView, 0, model_.bufferViews[bufferView].byteLength, extAt);
    DracoPrimitive decoded;
    try {
      decoded = decodeDraco(bytes, model_.bufferViews[bufferView].byteLength, attributeIds,
                            std::min(kMaxAccessorElements, options_.maxAccessorElements));
    } catch (const CompressionError& e) {
      fail(extAt, e.what());
    }
    PrimitiveData d;
    auto take = [&](const char* name, std::vector<glm::vec4>& into) {
      if (auto it = decoded.attributes.find(name); it != decoded.attributes.end()) into = std::move(it->second);
    };
    take("POSITION", d.positions);
    take("NORMAL", d.normals);
    take("TEXCOORD_0", d.uvs);
    take("TEXCOORD_1", d.uvs1);
    take("TANGENT", d.tangents);
    take("COLOR_0", d.colors);
    if (int a = attribute(prim, "COLOR_0"); a >= 0 && !d.colors.empty() && model_.accessors[a].type == TINYGLTF_TYPE_VEC3)
      for (glm::vec4& c : d.colors) c.w = 1;
    for (const glm::vec4& p : d.positions)
      if (!std::isfinite(p.x + p.y + p.z)) fail(extAt, "a decoded position is not finite");
    d.corners = std::move(decoded.indices);
    for (uint32_t i : d.corners)
      if (i >= d.positions.size()) fail(extAt, "a decoded index is out of range");
    return d;
  }

  void addPrimitive(const tinygltf::Primitive& prim, const std::string& at, const std::string& nodeAt,
                    const glm::dmat4& world) {
    auto draco = prim.extensions.find("KHR_draco_mesh_compression");
    PrimitiveData data = draco != prim.extensions.end() ? decodeDracoPrimitive(prim, draco->second, at) : readPrimitive(prim, at);
    const std::vector<glm::vec4>&positions = data.positions, &normals = data.normals, &uvs = data.uvs, &uvs1 = data.uvs1,
                            &colors = data.colors, &tangents = data.tangents;
    const std::vector<uint32_t>& corners = data.corners;
    size_t n = positions.size();
    noteUnsupportedAttributes(prim, at);
    scene_.vertexExtras |= !uvs1.empty() || !colors.empty();
    uint32_t material = defaultMaterialIndex_;
    if (prim.material >= 0) {
      if (size_t(prim.material) >= defaultMaterialIndex_) fail(at + "/material", "material " + std::to_string(prim.material) + " out of range");
      material = uint32_t(prim.material);
    }
    if (corners.empty()) return;

    glm::mat3 linear{glm::dmat3(world)};
    glm::mat3 normalMatrix = glm::transpose(glm::inverse(linear));
    bool mirrored = glm::determinant(linear) < 0;  // a mirroring transform flips the winding
    uint32_t base = uint32_t(scene_.vertices.size());
    for (size_t i = 0; i < n; ++i) {
      gpu::Vertex v{};
      glm::dvec3 p(world * glm::dvec4(glm::dvec3(positions[i]), 1));
      if (!(glm::length(p) < kMaxCoordinate))
        fail(nodeAt, "places vertex " + std::to_string(i) + " of " + at + " at a distance of " +
                         std::to_string(glm::length(p)) + " from the origin, beyond the renderer's limit of 1e30");
      worldPositions_.push_back(p);
      v.normal = normals.empty() ? glm::vec3(0) : glm::normalize(normalMatrix * glm::vec3(normals[i]));
      if (!tangents.empty()) v.tangent = glm::vec4(glm::normalize(linear * glm::vec3(tangents[i])), tangents[i].w < 0 ? -1.f : 1.f);
      v.uv = uvs.empty() ? glm::vec2(0) : glm::vec2(uvs[i]);
      v.uv1 = uvs1.empty() ? glm::vec2(0) : glm::vec2(uvs1[i]);
      const glm::vec4 color = colors.empty() ? glm::vec4(1) : colors[i];
      v.colorHalves = glm::uvec2(glm::packHalf2x16(glm::vec2(color.x, color.y)), glm::packHalf2x16(glm::vec2(color.z, color.w)));
      if (!std::isfinite(v.normal.x)) v.normal = glm::vec3(0);  // a zero NORMAL: fall back to flat
      scene_.vertices.push_back(v);
    }
    size_t firstTriangle = scene_.triangles.size();
    for (size_t t = 0; t < corners.size(); t += 3) {
      glm::uvec3 tri(base + corners[t], base + corners[t + 1], base + corners[t + 2]);
      if (mirrored) std::swap(tri.y, tri.z);
      glm::dvec3 a = worldPositions_[tri.x], b = worldPositions_[tri.y], c = worldPositions_[tri.z];
      if (glm::length(glm::cross(b - a, c - a)) == 0) {
        degenerateTriangles_++;
        continue;
      }
      scene_.triangles.push_back(tri);
      scene_.triangleMaterials.push_back(material);
    }
    if (tangents.empty() && !uvs.empty()) addUvTangents(firstTriangle, base, n);
  }

  // Per-vertex tangents from UV derivatives for primitives without TANGENT (normal maps and anisotropy
  // need a direction); an approximation of MikkTSpace that agrees with it for well-behaved UVs. The
  // sign w makes the bitangent cross(N, T) * w point along -dP/dv, "up" in a glTF image (whose v runs
  // down), also where the UVs are mirrored.
  void addUvTangents(size_t firstTriangle, uint32_t firstVertex, size_t vertexCount) {
    // Summed over each vertex's triangles: -dP/dv, and the face normals (for a primitive without NORMAL).
    std::vector<glm::vec3> up(vertexCount, glm::vec3(0)), faceNormals(vertexCount, glm::vec3(0));
    for (size_t t = firstTriangle; t < scene_.triangles.size(); ++t) {
      glm::uvec3 tri = scene_.triangles[t];
      gpu::Vertex &a = scene_.vertices[tri.x], &b = scene_.vertices[tri.y], &c = scene_.vertices[tri.z];
      glm::vec3 e1(worldPositions_[tri.y] - worldPositions_[tri.x]), e2(worldPositions_[tri.z] - worldPositions_[tri.x]);
      glm::vec2 d1 = b.uv - a.uv, d2 = c.uv - a.uv;
      float det = d1.x * d2.y - d2.x * d1.y;
      if (std::abs(det) < 1e-12f) continue;
      glm::vec3 tangent = (e1 * d2.y - e2 * d1.y) / det;
      glm::vec3 minusDpDv = (e1 * d2.x - e2 * d1.x) / det;
      for (gpu::Vertex* v : {&a, &b, &c}) v->tangent += glm::vec4(tangent, 0);
      for (uint32_t i : {tri.x, tri.y, tri.z}) {
        up[i - firstVertex] += minusDpDv;
        faceNormals[i - firstVertex] += glm::cross(e1, e2);
      }
    }
    for (size_t i = 0; i < vertexCount; ++i) {
      gpu::Vertex& v = scene_.vertices[firstVertex + i];
      glm::vec3 tangent(v.tangent);
      if (glm::length(tangent) == 0) continue;
      glm::vec3 normal = glm::length(v.normal) > 0 ? v.normal : faceNormals[i];
      float w = glm::dot(glm::cross(normal, tangent), up[i]) < 0 ? -1.f : 1.f;
      v.tangent = glm::vec4(glm::normalize(tangent), w);
    }
  }

  void addCamera(int index, const std::string& at, const glm::dmat4& world) {
    if (size_t(index) >= model_.cameras.size()) fail(at, "camera " + std::to_string(index) + " out of range");
    if (scene_.camera.fromFile || (options_.camera >= 0 && options_.camera != index)) return;
    const tinygltf::Camera& cam = model_.cameras[index];
    if (cam.type != "perspective") {
      std::string message = "/cameras/" + std::to_string(index) + ": only perspective cameras are supported";
      if (options_.camera == index) throw SceneError(path_.string() + ": " + message);
      scene_.warnings.push_back(message + "; skipped");
      return;
    }
    float yfov = float(cam.perspective.yfov);
    if (!(yfov > 0 && yfov < 3.14159f)) fail("/cameras/" + std::to_string(index) + "/perspective/yfov", "must be in (0, pi)");
    if (!(std::abs(glm::determinant(glm::dmat3(world))) > 1e-30))
      fail(at.substr(0, at.rfind('/')), "the camera's transform is singular (a scale of 0?): it has no view direction");
    cameraPosition_ = glm::dvec3(world[3]);
    if (!(glm::length(cameraPosition_) < kMaxCoordinate))
      fail(at.substr(0, at.rfind('/')), "places the camera beyond the renderer's limit of 1e30 from the origin");
    scene_.camera.forward = glm::normalize(glm::vec3(world * glm::dvec4(0, 0, -1, 0)));
    scene_.camera.up = glm::normalize(glm::vec3(world * glm::dvec4(0, 1, 0, 0)));
    scene_.camera.yfov = yfov;
    scene_.camera.fromFile = true;
  }

  void addLight(const tinygltf::Value& lightIndex, const std::string& at, const glm::dmat4& world) {
    if (!lightIndex.IsInt() || lightIndex.Get<int>() < 0 || size_t(lightIndex.Get<int>()) >= model_.lights.size())
      fail(at, "light index missing or out of range (" + std::to_string(model_.lights.size()) + " lights)");
    int index = lightIndex.Get<int>();
    const tinygltf::Light& light = model_.lights[index];
    std::string lightAt = "/extensions/KHR_lights_punctual/lights/" + std::to_string(index);
    PunctualLight out;
    glm::vec3 color(1);
    if (light.color.size() == 3) color = glm::vec3(light.color[0], light.color[1], light.color[2]);
    if (!std::isfinite(light.intensity) || light.intensity < 0) fail(lightAt + "/intensity", "must be finite and >= 0");
    if (light.intensity > kMaxRadiometric)
      fail(lightAt + "/intensity", std::to_string(light.intensity) + " is beyond the renderer's limit of 1e20");
    if (!std::isfinite(color.x + color.y + color.z) || glm::any(glm::lessThan(color, glm::vec3(0))))
      fail(lightAt + "/color", "must be finite and >= 0");
    out.intensity = color * float(light.intensity);
    if (!std::isfinite(out.intensity.x + out.intensity.y + out.intensity.z))
      fail(lightAt + "/intensity", "color * intensity exceeds single precision (3.4e38)");
    std::string nodeAt = at.substr(0, at.find("/extensions"));
    glm::dvec3 position(world[3]);
    if (!(glm::length(position) < kMaxCoordinate)) fail(nodeAt, "places the light beyond the renderer's limit of 1e30");
    lightPositions_.push_back(position);
    glm::dvec3 direction = glm::dmat3(world) * glm::dvec3(0, 0, -1);
    // A spot or directional light under a zero scale has no direction (it would silently emit nothing).
    if (light.type != "point" && !(glm::length(direction) > 1e-30))
      fail(nodeAt, "the light's transform is singular (a scale of 0?): a " + light.type + " light needs a direction");
    out.direction = glm::vec3(glm::normalize(direction));
    if (light.type == "point") {
      out.type = gpu::LIGHT_POINT;
    } else if (light.type == "spot") {
      out.type = gpu::LIGHT_SPOT;
      double inner = light.spot.innerConeAngle, outer = light.spot.outerConeAngle;
      if (!(inner >= 0 && inner < outer && outer <= M_PI / 2))
        fail(lightAt + "/spot", "cone angles must satisfy 0 <= inner < outer <= pi/2");
      out.cosInner = float(std::cos(inner));
      out.cosOuter = float(std::cos(outer));
    } else if (light.type == "directional") {
      out.type = gpu::LIGHT_DIRECTIONAL;
    } else {
      fail(lightAt + "/type", "unknown light type '" + light.type + "'");
    }
    if (light.range > 0) scene_.warnings.push_back(lightAt + "/range: ignored (lights fall off physically, 1/r^2)");
    scene_.punctualLights.push_back(out);
  }

  // Says which step found nothing: no nodes, no node with a mesh, or meshes without (non-degenerate)
  // triangles.
  [[noreturn]] void failNothingToRender() const {
    if (model_.nodes.empty()) fail("/nodes", "the file has no nodes: there is nothing to render");
    std::string roots = model_.scenes.empty() ? std::string("/nodes") : "/scenes/" + std::to_string(std::max(model_.defaultScene, 0)) + "/nodes";
    if (meshNodes_ == 0) fail(roots, "no node of the scene has a mesh: there is nothing to render");
    if (degenerateTriangles_)
      fail("/meshes", "every one of the scene's " + std::to_string(degenerateTriangles_) +
                          " triangles has zero area (e.g. all positions 0)");
    fail("/meshes", "the scene's meshes have no triangles (only points or lines, or empty primitives)");
  }

  // One warning for everything the file uses that the renderer ignores.
  void warnUnsupported() {
    const json& used = array("extensionsUsed");
    for (size_t i = 0; i < used.size(); ++i)
      if (used[i].is_string() && !kSupportedExtensions.count(used[i].get<std::string>()))
        noteUnsupported("extension " + used[i].get<std::string>(), "/extensionsUsed/" + std::to_string(i));
    if (!array("animations").empty()) noteUnsupported("animations (the scene renders as it stands)", "/animations");
    if (unsupported_.empty()) return;
    std::string message = "not supported, ignored:";
    for (const auto& [what, at] : unsupported_) message += (message.back() == ':' ? " " : "; ") + what + " (" + at + ")";
    scene_.warnings.push_back(message);
  }

  void finish() {
    warnUnsupported();
    if (degenerateTriangles_)
      scene_.warnings.push_back(std::to_string(degenerateTriangles_) + " zero-area triangles skipped");
    if (scene_.triangles.empty()) failNothingToRender();
    rebaseToOrigin();
    if (options_.environment.given()) scene_.environment = loadEnvironment(options_.environment);
    applyViewOptions();
    if (!scene_.camera.fromFile) {  // frame the bounds from +z
      glm::vec3 center = (scene_.boundsMin + scene_.boundsMax) * 0.5f;
      float radius = glm::length(scene_.boundsMax - scene_.boundsMin) * 0.5f;
      scene_.camera.position = center + glm::vec3(0, 0, radius / std::tan(scene_.camera.yfov * 0.5f) + radius);
      scene_.camera.forward = glm::vec3(0, 0, -1);
      scene_.warnings.push_back("no camera in the scene; framing it from +z");
    }
  }

  // The command line's camera over the file's (positions in the file's world space, so after the rebase
  // they move with the scene).
  void applyViewOptions() {
    const ViewOptions& v = options_.view;
    if (v.fovDegrees) scene_.camera.yfov = float(*v.fovDegrees * M_PI / 180);
    if (!v.lookFrom || !v.lookAt) return;
    const glm::dvec3 from(*v.lookFrom), at(*v.lookAt), up(v.up.value_or(glm::vec3(0, 1, 0)));
    const glm::dvec3 forward = at - from;
    if (!(glm::length(forward) > 0)) throw SceneError("--look-from and --look-at: the same point, no view direction");
    if (!(glm::length(glm::cross(glm::normalize(forward), up)) > 1e-6))
      throw SceneError("--up: along the view direction (or zero), no up for the camera");
    scene_.camera.position = glm::vec3(from - scene_.origin);
    scene_.camera.forward = glm::vec3(glm::normalize(forward));
    scene_.camera.up = glm::vec3(glm::normalize(up));
    scene_.camera.fromFile = true;  // as good as the file's: nothing left to frame
  }

  // Single precision keeps 24 bits of a coordinate: a scene 1e5 from the origin would keep 8 mm steps,
  // and ray offsets (256 ulps there) of 2 m. So the renderer works around the centre of the scene's
  // bounds, computed in double: world positions (geometry, camera, lights) are stored relative to it,
  // and Scene::origin says where it was. An image is then the same wherever the scene stands.
  void rebaseToOrigin() {
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (const auto& p : worldPositions_) lo = glm::min(lo, p), hi = glm::max(hi, p);
    scene_.origin = (lo + hi) * 0.5;
    for (size_t i = 0; i < worldPositions_.size(); ++i) scene_.vertices[i].position = glm::vec3(worldPositions_[i] - scene_.origin);
    for (size_t i = 0; i < lightPositions_.size(); ++i)
      scene_.punctualLights[i].position = glm::vec3(lightPositions_[i] - scene_.origin);
    scene_.camera.position = glm::vec3(cameraPosition_ - scene_.origin);
    scene_.boundsMin = glm::vec3(lo - scene_.origin);
    scene_.boundsMax = glm::vec3(hi - scene_.origin);
  }

  fs::path path_;
  std::string bytes_;
  SceneLoadOptions options_;
  json doc_;
  tinygltf::Model model_;
  Scene scene_;
  std::map<int, uint32_t> imageTextures_;
  std::map<TextureView, uint32_t> textureViewIndex_;
  std::vector<MeshoptView> meshoptViews_;
  bool documentRewritten_ = false;  // by prepareMeshopt
  std::map<std::string, std::string> unsupported_;  // what -> the first element using it
  uint32_t defaultMaterialIndex_ = 0;
  size_t degenerateTriangles_ = 0;
  size_t meshNodes_ = 0;  // nodes of the scene that carry a mesh
  std::vector<glm::dvec3> worldPositions_, lightPositions_;  // parallel to scene_.vertices, punctualLights
  glm::dvec3 cameraPosition_{0};
};

}  // namespace

Scene loadGltf(const std::string& path, const SceneLoadOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw SceneError(path + ": file not found");
  std::string bytes = readFile(path);
  // tinygltf takes the content's size as 32 bits; a .glb cannot be larger either.
  if (bytes.size() > UINT32_MAX) throw SceneError(path + ": larger than 4 GiB, the most a glTF file can be read as");
  return GltfLoader(path, std::move(bytes), options).load();
}

Scene loadGltfFromMemory(const std::string& bytes, const std::string& name, const SceneLoadOptions& options) {
  if (bytes.size() > UINT32_MAX) throw SceneError(name + ": larger than 4 GiB, the most a glTF file can be read as");
  return GltfLoader(name, bytes, options).load();
}

}  // namespace manylight
