// glTF loading: every bundled scene loads; malformed files fail with the file and the JSON pointer.
#include <filesystem>
#include <fstream>

#include "gltf_loader.h"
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
std::string loadError(const std::string& path) {
  try {
    loadGltf(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

void expectError(const json& doc, const std::string& name, const std::string& pointer, const std::string& words) {
  std::string path = writeDoc(doc, name);
  std::string message = loadError(path);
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
  doc["extensionsUsed"].push_back("KHR_draco_mesh_compression");
  doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  expectError(doc, "required-ext", "/extensionsRequired/0", "'KHR_draco_mesh_compression' is not supported");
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

}  // namespace
}  // namespace manylight::test
