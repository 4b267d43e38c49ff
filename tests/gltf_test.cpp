// glTF loading: every bundled scene loads; malformed files fail with the file and the JSON pointer.
#include <chrono>
#include <filesystem>
#include <fstream>

#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

using json = nlohmann::json;

// One quad (two triangles) with a material and a camera: the base every malformed case mutates.
GltfBuilder quadScene() {
  GltfBuilder b;
  int m = b.addMaterial(lambertMaterial(glm::vec3(0.5f)));
  b.addMesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3}, m);
  b.setCamera({0.5f, 0.5f, 2}, 0.8f);
  return b;
}

std::string writeDoc(const json& doc, const std::string& name) {
  return GltfBuilder::write(doc, tempDir("gltf-" + name) + "/" + name + ".gltf");
}

// Loads and returns the SceneError message ("" when it loaded).
std::string loadError(const std::string& path, const SceneLoadOptions& options = {}) {
  try {
    loadGltf(path, options);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

void expectError(const json& doc, const std::string& name, const std::string& pointer, const std::string& words) {
  std::string path = writeDoc(doc, name);
  std::string message = loadError(path);
  ASSERT_FALSE(message.empty()) << name << " loaded";
  EXPECT_NE(message.find(path), std::string::npos) << "message does not name the file: " << message;
  EXPECT_NE(message.find(pointer), std::string::npos) << "expected " << pointer << " in: " << message;
  EXPECT_NE(message.find(words), std::string::npos) << "expected '" << words << "' in: " << message;
}

TEST(Gltf, EveryBundledSceneLoads) {
  size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(MANYLIGHT_SOURCE_DIR) + "/scenes")) {
    std::string ext = entry.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    Scene scene = loadGltf(entry.path().string());
    EXPECT_GT(scene.triangles.size(), 0u) << entry.path();
    EXPECT_TRUE(scene.camera.fromFile) << entry.path() << " should carry its own camera";
    count++;
  }
  EXPECT_GE(count, 1u);
}

TEST(Gltf, CornellBoxHasItsLightAndLambertWalls) {
  Scene scene = loadGltf(kCornell);
  EXPECT_EQ(scene.triangles.size(), 36u);
  size_t emissive = 0;
  for (uint32_t m : scene.triangleMaterials) emissive += scene.materials[m].emission.x > 0;
  EXPECT_EQ(emissive, 2u);
  for (const auto& m : scene.materials)
    if (m.emission.x > 0) {
      EXPECT_FLOAT_EQ(m.emission.x, 17.0f);  // emissiveFactor * emissiveStrength
    }
  EXPECT_FLOAT_EQ(scene.materials[0].specularFactor, 0.0f);
}

TEST(Gltf, TransformsAndWindingAreApplied) {
  GltfBuilder b = quadScene();
  json doc = b.document();
  doc["nodes"][0]["scale"] = {-2.0, 1.0, 1.0};  // mirrored: the loader must flip the winding back
  doc["nodes"][0]["translation"] = {0.0, 0.0, -3.0};
  Scene scene = loadGltf(writeDoc(doc, "mirror"));
  glm::uvec3 t = scene.triangles[0];
  glm::vec3 n = glm::cross(scene.vertices[t.y].position - scene.vertices[t.x].position,
                           scene.vertices[t.z].position - scene.vertices[t.x].position);
  EXPECT_GT(n.z, 0) << "front face must still face +z after a mirroring scale";
  // Positions are stored relative to Scene::origin (the centre of the bounds); in the file's world:
  EXPECT_FLOAT_EQ(scene.boundsMin.x + float(scene.origin.x), -2.0f);
  EXPECT_FLOAT_EQ(scene.boundsMin.z + float(scene.origin.z), -3.0f);
}

TEST(Gltf, StripsAndFansBecomeTriangles) {
  json doc = quadScene().document();
  doc["meshes"][0]["primitives"][0]["mode"] = 5;  // strip: (0,1,2) (2,1,0) (2,0,2) (2,0,3)
  EXPECT_EQ(loadGltf(writeDoc(doc, "strip")).triangles.size(), 3u);  // the zero-area one is dropped
  doc["meshes"][0]["primitives"][0]["mode"] = 6;  // fan around 0: (0,1,2) (0,2,0) (0,0,2) (0,2,3)
  EXPECT_EQ(loadGltf(writeDoc(doc, "fan")).triangles.size(), 2u);
}

TEST(Gltf, PointsAreSkippedWithAWarning) {
  json doc = quadScene().document();
  json points = doc["meshes"][0]["primitives"][0];
  points["mode"] = 0;
  doc["meshes"][0]["primitives"].push_back(points);
  Scene scene = loadGltf(writeDoc(doc, "points"));
  EXPECT_EQ(scene.triangles.size(), 2u);
  bool warned = false;
  for (auto& w : scene.warnings) warned |= w.find("/meshes/0/primitives/1") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Gltf, BinaryGlbLoads) {
  std::string path = quadScene().writeGlb(tempDir("gltf-glb") + "/quad.glb");
  Scene scene = loadGltf(path);
  EXPECT_EQ(scene.triangles.size(), 2u);
  EXPECT_TRUE(scene.camera.fromFile);
}

TEST(Gltf, MissingFile) {
  std::string message = loadError("/nonexistent/scene.gltf");
  EXPECT_NE(message.find("/nonexistent/scene.gltf: file not found"), std::string::npos) << message;
}

TEST(Gltf, MissingBufferFile) {
  json doc = quadScene().document();
  doc["buffers"][0]["uri"] = "missing.bin";
  expectError(doc, "missing-buffer", "/buffers/0/uri", "file not found");
}

TEST(Gltf, OutOfRangeIndex) {
  GltfBuilder b;
  b.addMesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {0, 1, 7}, -1);
  expectError(b.document(), "bad-index", "/meshes/0/primitives/0/indices", "index 7 at position 2 is out of range");
}

TEST(Gltf, AccessorCountOverrunsItsBufferView) {
  json doc = quadScene().document();
  doc["accessors"][0]["count"] = 400;
  expectError(doc, "bad-count", "/accessors/0", "overruns");
}

TEST(Gltf, StrideSmallerThanElement) {
  json doc = quadScene().document();
  doc["bufferViews"][0]["byteStride"] = 4;
  expectError(doc, "bad-stride", "/bufferViews/0/byteStride", "smaller than the element");
}

TEST(Gltf, AccessorIndexOutOfRange) {
  json doc = quadScene().document();
  doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42;
  expectError(doc, "bad-accessor", "/meshes/0/primitives/0/attributes/POSITION", "out of range");
}

TEST(Gltf, UnsupportedRequiredExtension) {
  json doc = quadScene().document();
  doc["extensionsUsed"].push_back("KHR_texture_basisu");
  doc["extensionsRequired"] = {"KHR_texture_basisu"};
  expectError(doc, "required-ext", "/extensionsRequired/0", "'KHR_texture_basisu' is not supported");
}

TEST(Gltf, NodeCycle) {
  json doc = quadScene().document();
  doc["nodes"][0]["children"] = {1};
  doc["nodes"][1]["children"] = {0};
  expectError(doc, "cycle", "/nodes/1/children/0", "cycle");
}

TEST(Gltf, OutOfRangeAndNonFiniteFactors) {
  json doc = quadScene().document();
  doc["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = 1.5;
  expectError(doc, "roughness", "/materials/0/pbrMetallicRoughness/roughnessFactor", "outside [0");
  doc = quadScene().document();
  std::string text = doc.dump();
  text.replace(text.find("\"metallicFactor\":0.0"), 20, "\"metallicFactor\":1e999");
  std::string path = tempDir("gltf-nonfinite") + "/nonfinite.gltf";
  std::ofstream(path) << text;
  std::string message = loadError(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("/materials/0/pbrMetallicRoughness/metallicFactor"), std::string::npos) << message;
  EXPECT_NE(message.find("overflow"), std::string::npos) << message;
}

TEST(Gltf, MalformedJson) {
  std::string path = tempDir("gltf-json") + "/broken.gltf";
  std::ofstream(path) << "{\"asset\": {\"version\": \"2.0\"";
  EXPECT_NE(loadError(path).find("not valid JSON"), std::string::npos);
}

TEST(Gltf, PunctualLightsAndCameraSelection) {
  GltfBuilder b = quadScene();
  b.addPointLight({0, 2, 0}, {1, 0.5f, 0.25f}, 8);
  json doc = b.document();
  Scene scene = loadGltf(writeDoc(doc, "lights"));
  ASSERT_EQ(scene.punctualLights.size(), 1u);
  EXPECT_FLOAT_EQ(scene.punctualLights[0].intensity.y, 4.0f);  // color * intensity, no photometric conversion
  EXPECT_FLOAT_EQ(scene.punctualLights[0].position.y + float(scene.origin.y), 2.0f);  // relative to the origin
  SceneLoadOptions options;
  options.camera = 3;
  try {
    loadGltf(writeDoc(doc, "camera"), options);
    ADD_FAILURE() << "camera 3 does not exist";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("camera 3"), std::string::npos) << e.what();
  }
}

// --look-from / --look-at place the camera in the file's world space whatever the file's own camera (so
// the file's camera given back is the file's camera), --fov sets its field of view, and a file without a
// camera is framed from +Z with the field of view given.
TEST(Gltf, TheCommandLinesCameraOverridesTheFilesInItsWorldSpace) {
  GltfBuilder b = quadScene();  // its camera at (0.5, 0.5, 2) looking along -z
  const std::string path = writeDoc(transformed(b.document(), {1e4f, 0, 0}, 1), "view");
  const Scene own = loadGltf(path);
  SceneLoadOptions given;
  given.view.lookFrom = glm::vec3(1e4f + 0.5f, 0.5f, 2);
  given.view.lookAt = glm::vec3(1e4f + 0.5f, 0.5f, -5);
  given.view.fovDegrees = 30;
  const Scene viewed = loadGltf(path, given);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(viewed.camera.position[i], own.camera.position[i], 1e-3) << i;
    EXPECT_NEAR(viewed.camera.forward[i], own.camera.forward[i], 1e-6) << i;
  }
  EXPECT_NEAR(viewed.camera.yfov, 30 * M_PI / 180, 1e-6);
  given.view.lookAt = given.view.lookFrom;
  EXPECT_NE(loadError(path, given).find("no view direction"), std::string::npos);
  given.view.lookAt = glm::vec3(1e4f + 0.5f, 5, 2);
  given.view.up = glm::vec3(0, 2, 0);  // along the view
  EXPECT_NE(loadError(path, given).find("--up"), std::string::npos);

  json noCamera = b.document();
  noCamera.erase("cameras");
  for (auto& node : noCamera["nodes"]) node.erase("camera");
  SceneLoadOptions fov;
  fov.view.fovDegrees = 20;
  const Scene framed = loadGltf(writeDoc(noCamera, "framed"), fov);
  EXPECT_FALSE(framed.camera.fromFile);
  EXPECT_NEAR(framed.camera.yfov, 20 * M_PI / 180, 1e-6);
  EXPECT_EQ(framed.camera.forward, glm::vec3(0, 0, -1));
  // The bounding sphere (radius sqrt(2) / 2 about the quad's centre) lies inside the view.
  const float distance = glm::length(framed.camera.position);
  EXPECT_GT(std::sin(framed.camera.yfov / 2) * distance, std::sqrt(2.0f) / 2);
}

// A file with nothing to render says which part is missing, not just "no triangles".
TEST(Gltf, NothingToRenderSaysWhatIsMissing) {
  json doc = quadScene().document();
  doc["nodes"] = json::array();
  doc["scenes"][0]["nodes"] = json::array();
  expectError(doc, "no-nodes", "/nodes", "has no nodes");
  doc = quadScene().document();
  doc["nodes"][0].erase("mesh");
  expectError(doc, "no-mesh-node", "/scenes/0/nodes", "no node of the scene has a mesh");
  GltfBuilder b;
  b.addMesh({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, {0, 1, 2}, -1);
  expectError(b.document(), "zero-positions", "/meshes", "zero area");
  doc = quadScene().document();
  doc["meshes"][0]["primitives"][0]["mode"] = 1;  // lines
  expectError(doc, "only-lines", "/meshes", "only points or lines");
}

// ---- hostile and extreme files: refused before anything reads outside a buffer, overflows or
// runs for minutes ----

// Offsets and counts near 2^64 wrapped the bounds arithmetic (offset + length compared with the size):
// the reader then read outside the buffer, or asked for a vector larger than max_size().
TEST(Gltf, OffsetsAndCountsNearTwoToTheSixtyFourAreRefused) {
  // The quad's positions: accessor 0, 4 vec3 (48 bytes) in bufferView 0 (48 bytes) of a 72-byte buffer.
  // 2^64 - 24 + 48 wraps to 24 <= 48, and 2^64 - 8 + 48 wraps to 40 <= 72: both passed the old check and
  // pointed the reader 24 or 8 bytes before the buffer. Offsets beyond 2^63 are refused as such; below,
  // the bounds arithmetic must not wrap either.
  json doc = quadScene().document();
  doc["accessors"][0]["byteOffset"] = uint64_t(0) - 24;
  expectError(doc, "accessor-offset", "/accessors/0/byteOffset", "is outside [0, 9223372036854775807]");
  doc = quadScene().document();
  doc["bufferViews"][0]["byteOffset"] = uint64_t(0) - 8;
  expectError(doc, "view-offset", "/bufferViews/0/byteOffset", "is outside [0, 9223372036854775807]");
  doc = quadScene().document();
  doc["accessors"][0]["byteOffset"] = (uint64_t(1) << 63) - 8;
  expectError(doc, "accessor-offset-63", "/accessors/0", "overruns");
  doc = quadScene().document();
  doc["bufferViews"][0]["byteOffset"] = (uint64_t(1) << 63) - 8;
  expectError(doc, "view-offset-63", "/bufferViews/0", "exceeds buffer 0");
  doc = quadScene().document();
  doc["accessors"][0]["count"] = (uint64_t(0) - 64) / 12;
  expectError(doc, "count", "/accessors/0/count", "exceeds the limit");
  doc = quadScene().document();  // a count with no bufferView is all zeros, but still needs its memory
  doc["accessors"][0].erase("bufferView");
  doc["accessors"][0]["count"] = uint64_t(1) << 40;
  expectError(doc, "zero-count", "/accessors/0/count", "exceeds the limit");
}

// The fuzzer's lower element limit: the same refusal, at the limit it is given.
TEST(Gltf, TheAccessorElementLimitCanBeLowered) {
  std::string path = writeDoc(quadScene().document(), "element-limit");
  SceneLoadOptions options;
  options.maxAccessorElements = 3;  // the quad has 4 positions
  std::string message = loadError(path, options);
  EXPECT_NE(message.find("/accessors/0/count: count 4 exceeds the limit of 3 elements"), std::string::npos) << message;
  options.maxAccessorElements = 6;  // and 6 indices
  EXPECT_EQ(loadError(path, options), "");
}

// The specification makes nodes strict trees; a node listed twice as a child made the scene exponential
// (40 levels of two references each: 2^40 instances from a 10 KB file).
TEST(Gltf, ANodeWithTwoParentsIsRefused) {
  json doc = quadScene().document();
  doc["nodes"].push_back({{"children", {0}}});
  doc["nodes"].push_back({{"children", {0}}});
  doc["scenes"][0]["nodes"] = {2, 3};
  expectError(doc, "two-parents", "/nodes/3/children/0", "already a child of node 2");
  doc = quadScene().document();
  doc["nodes"].push_back({{"children", {0}}});
  doc["scenes"][0]["nodes"].push_back(2);  // node 0 is both a root and node 2's child
  expectError(doc, "root-and-child", "/scenes/0/nodes/0", "a root of the scene and a child of node 2");
}

TEST(Gltf, AnExponentialNodeGraphIsRefusedAtOnce) {
  json doc = quadScene().document();
  size_t below = 0;  // node 0 holds the mesh
  for (int level = 0; level < 40; ++level) {
    doc["nodes"].push_back({{"children", {below, below}}});
    below = doc["nodes"].size() - 1;
  }
  doc["scenes"][0]["nodes"] = {below, 1};  // the top of the chain and the camera
  auto start = std::chrono::steady_clock::now();
  EXPECT_NE(loadError(writeDoc(doc, "exponential")).find("already a child"), std::string::npos);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
}

// Positions near float's limit made BVH centroids overflow to infinity and the bin index int(NaN).
TEST(Gltf, PositionsBeyondTheCoordinateLimitAreRefused) {
  json doc = quadScene().document();
  doc["nodes"][0]["scale"] = {1e31, 1e31, 1e31};
  expectError(doc, "huge-scale", "/nodes/0", "beyond the renderer's limit");
}

// Radiometric values beyond single precision gave black images or +Inf pixels without a word.
TEST(Gltf, IntensitiesBeyondTheLimitAreRefused) {
  GltfBuilder b = quadScene();
  b.addPointLight({0, 2, 0}, {1, 1, 1}, 1);
  json doc = b.document();
  for (double intensity : {1e39, 1e25}) {  // beyond float, and beyond the 1e20 limit
    doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = intensity;
    expectError(doc, "intensity", "/extensions/KHR_lights_punctual/lights/0/intensity", "limit");
  }
  doc = quadScene().document();
  doc["materials"][0]["emissiveFactor"] = {1, 1, 1};
  doc["materials"][0]["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", 3e38}};
  expectError(doc, "strength", "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
                "outside");
}

// A camera or a spot light under a zero scale has no direction: refused, naming the node.
TEST(Gltf, SingularCameraAndLightTransformsAreRefused) {
  json doc = quadScene().document();
  doc["nodes"][1]["scale"] = {0, 0, 0};  // node 1 is the camera
  expectError(doc, "camera-scale", "/nodes/1", "singular");
  GltfBuilder b = quadScene();
  b.addLight({{"type", "spot"}, {"intensity", 5}, {"spot", {{"outerConeAngle", 0.5}}}}, {0, 2, 0});
  doc = b.document();
  doc["nodes"].back()["scale"] = {0, 0, 0};
  expectError(doc, "spot-scale", "/nodes/" + std::to_string(doc["nodes"].size() - 1), "singular");
}

// URIs that leave the scene's folder read other files of the machine: refused unless asked for.
TEST(Gltf, UrisOutsideTheSceneFolderAreRefused) {
  json doc = quadScene().document();
  std::string dir = tempDir("robust-uri");
  std::string data = doc["buffers"][0]["uri"].get<std::string>();
  // The buffer as a file one folder up, and the scene in a subfolder that names it with "..".
  std::string bin = dir + "/outside.bin";
  std::vector<uint8_t> bytes = base64Decode(data.substr(data.find(',') + 1));
  std::ofstream(bin, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  std::filesystem::create_directories(dir + "/scene");
  for (const std::string& uri : {std::string("../outside.bin"), std::string("%2e%2e/outside.bin"), bin,
                                 std::string("file:///etc/passwd")}) {
    doc["buffers"][0]["uri"] = uri;
    std::string path = GltfBuilder::write(doc, dir + "/scene/scene.gltf");
    std::string message = loadError(path);
    EXPECT_NE(message.find("/buffers/0/uri"), std::string::npos) << uri << ": " << message;
    EXPECT_NE(message.find("leaves the scene's folder"), std::string::npos) << uri << ": " << message;
  }
  doc["buffers"][0]["uri"] = "../outside.bin";
  std::string path = GltfBuilder::write(doc, dir + "/scene/scene.gltf");
  SceneLoadOptions allow;
  allow.allowOutsideFiles = true;
  EXPECT_EQ(loadError(path, allow), "") << "--allow-outside-files must let it load";
}

TEST(Gltf, JsonSyntaxErrorsDoNotBlameFactors) {
  std::string path = tempDir("robust-json") + "/broken.gltf";
  std::ofstream(path) << "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [}";
  std::string message = loadError(path);
  EXPECT_NE(message.find("not valid JSON"), std::string::npos) << message;
  EXPECT_EQ(message.find("non-finite"), std::string::npos) << message;
  EXPECT_EQ(message.find("factor"), std::string::npos) << message;
}

}  // namespace
}  // namespace manylight::test

namespace manylight::test {
namespace {

// Every input that ever crashed the loader or the BVH builder (the fuzzer's findings, and whatever
// the fuzzer finds: tools/run-sanitizers.sh leaves them as build-sanitize/fuzz-crash-*) is a file in
// tests/fuzz/regressions. Each must be refused with a SceneError naming itself, or load, and then build
// its BVH and light list (the fuzzer's path), with nothing else thrown. Under the sanitizer job any
// read outside a buffer fails here too.
TEST(GltfRegressions, EveryInputThatEverCrashedIsRefusedCleanly) {
  const std::filesystem::path dir = std::filesystem::path(MANYLIGHT_SOURCE_DIR) / "tests/fuzz/regressions";
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    const std::string path = entry.path().string();
    try {
      Scene scene = loadGltf(path);
      HostSceneData host = prepareSceneData(scene);
      EXPECT_EQ(host.ordered.size(), scene.triangles.size()) << path;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": /"), std::string::npos) << "names no element: " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << e.what();
    }
  }
  EXPECT_GE(files, 9u);
}

}  // namespace
}  // namespace manylight::test
