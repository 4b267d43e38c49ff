// Hostile and extreme glTF files (issue 15's findings): each is refused with the file and the element
// named, before anything reads outside a buffer, overflows, or runs for minutes. No device needed.
#include <chrono>
#include <filesystem>
#include <fstream>

#include "bvh.h"
#include "gltf_loader.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

using json = nlohmann::json;

GltfBuilder quad() {
  GltfBuilder b;
  int m = b.addMaterial(lambertMaterial(glm::vec3(0.5f)));
  b.addMesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3}, m);
  b.setCamera({0.5f, 0.5f, 2}, 0.8f);
  return b;
}

std::string write(const json& doc, const std::string& name) {
  return GltfBuilder::write(doc, tempDir("robust-" + name) + "/" + name + ".gltf");
}

std::string loadError(const std::string& path, const SceneLoadOptions& options = {}) {
  try {
    loadGltf(path, options);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// The message names the file, the element (a JSON pointer) and says what is wrong.
void expectRefused(const json& doc, const std::string& name, const std::string& pointer, const std::string& words) {
  std::string path = write(doc, name);
  std::string message = loadError(path);
  ASSERT_FALSE(message.empty()) << name << " loaded";
  EXPECT_NE(message.find(path), std::string::npos) << "the file is not named: " << message;
  EXPECT_NE(message.find(pointer), std::string::npos) << "expected " << pointer << " in: " << message;
  EXPECT_NE(message.find(words), std::string::npos) << "expected '" << words << "' in: " << message;
}

// Offsets and counts near 2^64 wrapped the bounds arithmetic (offset + length compared with the size):
// the reader then read outside the buffer, or asked for a vector larger than max_size().
TEST(Robustness, OffsetsAndCountsNearTwoToTheSixtyFourAreRefused) {
  // The quad's positions: accessor 0, 4 vec3 (48 bytes) in bufferView 0 (48 bytes) of a 72-byte buffer.
  // 2^64 - 24 + 48 wraps to 24 <= 48, and 2^64 - 8 + 48 wraps to 40 <= 72: both passed the old check and
  // pointed the reader 24 or 8 bytes before the buffer.
  json doc = quad().document();
  doc["accessors"][0]["byteOffset"] = uint64_t(0) - 24;
  expectRefused(doc, "accessor-offset", "/accessors/0", "overruns");
  doc = quad().document();
  doc["bufferViews"][0]["byteOffset"] = uint64_t(0) - 8;
  expectRefused(doc, "view-offset", "/bufferViews/0", "exceeds buffer 0");
  doc = quad().document();
  doc["accessors"][0]["count"] = (uint64_t(0) - 64) / 12;
  expectRefused(doc, "count", "/accessors/0/count", "exceeds the limit");
  doc = quad().document();  // a count with no bufferView is all zeros, but still needs its memory
  doc["accessors"][0].erase("bufferView");
  doc["accessors"][0]["count"] = uint64_t(1) << 40;
  expectRefused(doc, "zero-count", "/accessors/0/count", "exceeds the limit");
}

// The specification makes nodes strict trees; a node listed twice as a child made the scene exponential
// (40 levels of two references each: 2^40 instances from a 10 KB file).
TEST(Robustness, ANodeWithTwoParentsIsRefused) {
  json doc = quad().document();
  doc["nodes"].push_back({{"children", {0}}});
  doc["nodes"].push_back({{"children", {0}}});
  doc["scenes"][0]["nodes"] = {2, 3};
  expectRefused(doc, "two-parents", "/nodes/3/children/0", "already a child of node 2");
  doc = quad().document();
  doc["nodes"].push_back({{"children", {0}}});
  doc["scenes"][0]["nodes"].push_back(2);  // node 0 is both a root and node 2's child
  expectRefused(doc, "root-and-child", "/scenes/0/nodes/0", "a root of the scene and a child of node 2");
}

TEST(Robustness, AnExponentialNodeGraphIsRefusedAtOnce) {
  json doc = quad().document();
  size_t below = 0;  // node 0 holds the mesh
  for (int level = 0; level < 40; ++level) {
    doc["nodes"].push_back({{"children", {below, below}}});
    below = doc["nodes"].size() - 1;
  }
  doc["scenes"][0]["nodes"] = {below, 1};  // the top of the chain and the camera
  auto start = std::chrono::steady_clock::now();
  EXPECT_NE(loadError(write(doc, "exponential")).find("already a child"), std::string::npos);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
}

// Positions near float's limit made BVH centroids overflow to infinity and the bin index int(NaN).
TEST(Robustness, PositionsBeyondTheCoordinateLimitAreRefused) {
  json doc = quad().document();
  doc["nodes"][0]["scale"] = {1e31, 1e31, 1e31};
  expectRefused(doc, "huge-scale", "/nodes/0", "beyond the renderer's limit");
}

TEST(Robustness, BvhBuilderSurvivesHugeAndFlatInput) {
  std::vector<gpu::TriangleGeometry> tris;
  for (int i = 0; i < 64; ++i) {
    float x = 3e38f * (i % 2 ? 1 : -1);  // centroids whose sum overflows float
    tris.push_back({{x, float(i), 0}, {-x * 0.5f, 1, 0}, {0, 0, 1}});
  }
  for (int i = 0; i < 64; ++i) tris.push_back({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});  // coincident
  Bvh bvh = buildBvh(tris);
  EXPECT_GT(bvh.nodes.size(), 1u);
  EXPECT_EQ(bvh.triangleOrder.size(), tris.size());
}

// Radiometric values beyond single precision gave black images or +Inf pixels without a word.
TEST(Robustness, IntensitiesBeyondTheLimitAreRefused) {
  GltfBuilder b = quad();
  b.addPointLight({0, 2, 0}, {1, 1, 1}, 1);
  json doc = b.document();
  for (double intensity : {1e39, 1e25}) {  // beyond float, and beyond the 1e20 limit
    doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = intensity;
    expectRefused(doc, "intensity", "/extensions/KHR_lights_punctual/lights/0/intensity", "limit");
  }
  doc = quad().document();
  doc["materials"][0]["emissiveFactor"] = {1, 1, 1};
  doc["materials"][0]["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", 3e38}};
  expectRefused(doc, "strength", "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
                "outside");
}

// A camera or a spot light under a zero scale has no direction: refused, naming the node.
TEST(Robustness, SingularCameraAndLightTransformsAreRefused) {
  json doc = quad().document();
  doc["nodes"][1]["scale"] = {0, 0, 0};  // node 1 is the camera
  expectRefused(doc, "camera-scale", "/nodes/1", "singular");
  GltfBuilder b = quad();
  b.addLight({{"type", "spot"}, {"intensity", 5}, {"spot", {{"outerConeAngle", 0.5}}}}, {0, 2, 0});
  doc = b.document();
  doc["nodes"].back()["scale"] = {0, 0, 0};
  expectRefused(doc, "spot-scale", "/nodes/" + std::to_string(doc["nodes"].size() - 1), "singular");
}

// URIs that leave the scene's folder read other files of the machine: refused unless asked for.
TEST(Robustness, UrisOutsideTheSceneFolderAreRefused) {
  json doc = quad().document();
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

TEST(Robustness, JsonSyntaxErrorsDoNotBlameFactors) {
  std::string path = tempDir("robust-json") + "/broken.gltf";
  std::ofstream(path) << "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [}";
  std::string message = loadError(path);
  EXPECT_NE(message.find("not valid JSON"), std::string::npos) << message;
  EXPECT_EQ(message.find("non-finite"), std::string::npos) << message;
  EXPECT_EQ(message.find("factor"), std::string::npos) << message;
}

}  // namespace
}  // namespace manylight::test
