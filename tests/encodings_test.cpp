// Encoded meshes render the mesh they encode: KHR_mesh_quantization (integer positions under a node scale,
// normalized normals), sparse accessors, EXT_meshopt_compression (lossless: the same image) and
// KHR_draco_mesh_compression (quantized: the same image to 0.5 %), each variant made here with the
// encoders; truncated and corrupt streams are refused naming the element.
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <gtest/gtest.h>
#include <meshoptimizer.h>

#include <cmath>
#include <cstring>

#include "scene/gltf_loader.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

using json = nlohmann::json;

// A sphere of radius 1 (mesh 1, node 1) on a floor (mesh 0), lit by a sun from above and to the side.
struct SphereScene {
  std::vector<glm::vec3> positions, normals;
  std::vector<uint32_t> indices;
  json document;
};

SphereScene sphereScene() {
  SphereScene s;
  icosphere(2, 1, false, s.positions, s.indices);
  for (glm::vec3 p : s.positions) s.normals.push_back(glm::normalize(p));
  GltfBuilder b;
  b.addMesh({{-5, -1, -5}, {-5, -1, 5}, {5, -1, 5}, {5, -1, -5}}, {0, 1, 2, 0, 2, 3},
            b.addMaterial(lambertMaterial(glm::vec3(0.8f, 0.5f, 0.2f))));
  b.addMesh(s.positions, s.indices, b.addMaterial(lambertMaterial(glm::vec3(0.3f, 0.6f, 0.9f))), s.normals);
  b.addLight({{"type", "directional"}, {"intensity", 2.0}}, {0, 5, 0}, {-0.35355339f, 0.35355339f, 0.14644661f, 0.85355339f});
  b.setCamera({0, 0.5f, 4}, 0.8f);
  s.document = b.document();
  return s;
}

// Appends `bytes` to the document as a buffer of its own (a data URI) with one bufferView over it.
int addBufferView(json& doc, const std::vector<uint8_t>& bytes, int byteStride = 0) {
  doc["buffers"].push_back({{"uri", "data:application/octet-stream;base64," + base64(bytes)}, {"byteLength", bytes.size()}});
  json view = {{"buffer", doc["buffers"].size() - 1}, {"byteLength", bytes.size()}};
  if (byteStride) view["byteStride"] = byteStride;
  doc["bufferViews"].push_back(view);
  return int(doc["bufferViews"].size()) - 1;
}

int addAccessor(json& doc, const json& accessor) {
  doc["accessors"].push_back(accessor);
  return int(doc["accessors"].size()) - 1;
}

template <class T>
std::vector<uint8_t> bytesOf(const std::vector<T>& values) {
  std::vector<uint8_t> out(values.size() * sizeof(T));
  memcpy(out.data(), values.data(), out.size());
  return out;
}

json& spherePrimitive(json& doc) { return doc["meshes"][1]["primitives"][0]; }

void requireExtension(json& doc, const std::string& name) {
  doc["extensionsUsed"].push_back(name);
  doc["extensionsRequired"].push_back(name);
}

class Encodings : public GpuTest {
 protected:
  static Image render(const json& doc, const std::string& tag, bool glb = false) {
    const std::string dir = tempDir(tag);
    const std::string path = glb ? GltfBuilder::writeGlb(doc, dir + "/scene.glb") : GltfBuilder::write(doc, dir + "/scene.gltf");
    GpuScene scene = uploadScene(context(), loadGltf(path));
    MethodRun run = runArgs(scene, "--method pt --spp 8", 24, 24);
    destroyGpuScene(context(), scene);
    expectCleanRender(run.output);
    return run.output.image;
  }
  static void expectSameImage(const Image& a, const Image& b, double tolerance, const std::string& what) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(imageMean(a, c) / imageMean(b, c), 1.0, tolerance) << what << ", channel " << c;
  }
};

// Positions as 16-bit integers under a node scale of 1/32767, normals as normalized bytes: the sphere
// moves by at most 1.5e-5 and its normals tilt by at most 0.5 degrees.
TEST_F(Encodings, AQuantizedMeshRendersTheFloatMesh) {
  SphereScene s = sphereScene();
  json doc = s.document;
  const float step = 1.0f / 32767;
  // Elements padded to 4-byte boundaries, as glTF asks of vertex attributes: 8 bytes a position, 4 a normal.
  std::vector<int16_t> padded;
  std::vector<int8_t> paddedNormals;
  for (size_t i = 0; i < s.positions.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      padded.push_back(int16_t(std::lround(s.positions[i][c] / step)));
      paddedNormals.push_back(int8_t(std::lround(s.normals[i][c] * 127)));
    }
    padded.push_back(0);
    paddedNormals.push_back(0);
  }
  const size_t n = s.positions.size();
  spherePrimitive(doc)["attributes"]["POSITION"] = addAccessor(
      doc, {{"bufferView", addBufferView(doc, bytesOf(padded), 8)}, {"componentType", 5122}, {"count", n}, {"type", "VEC3"},
            {"min", {-32767, -32767, -32767}}, {"max", {32767, 32767, 32767}}});
  spherePrimitive(doc)["attributes"]["NORMAL"] = addAccessor(
      doc, {{"bufferView", addBufferView(doc, bytesOf(paddedNormals), 4)}, {"componentType", 5120}, {"normalized", true},
            {"count", n}, {"type", "VEC3"}});
  doc["nodes"][1]["scale"] = {step, step, step};
  requireExtension(doc, "KHR_mesh_quantization");
  expectSameImage(render(doc, "quantized"), render(s.document, "quantized-float"), 5e-3, "quantized");
}

// A sparse accessor is its base with its substitutions: positions whose first 40 are zeros in the base
// and restored by the sparse part, and normals with no base at all (every value sparse), render the
// same image bit for bit.
TEST_F(Encodings, SparseAccessorsSubstituteTheirValues) {
  SphereScene s = sphereScene();
  json doc = s.document;
  const size_t n = s.positions.size(), restored = 40;
  std::vector<glm::vec3> base = s.positions;
  std::fill(base.begin(), base.begin() + restored, glm::vec3(0));
  std::vector<uint16_t> positionIndices;
  for (size_t i = 0; i < restored; ++i) positionIndices.push_back(uint16_t(i));
  const std::vector<glm::vec3> restoredValues(s.positions.begin(), s.positions.begin() + restored);
  spherePrimitive(doc)["attributes"]["POSITION"] = addAccessor(
      doc, {{"bufferView", addBufferView(doc, bytesOf(base))}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"},
            {"sparse", {{"count", restored},
                        {"indices", {{"bufferView", addBufferView(doc, bytesOf(positionIndices))}, {"componentType", 5123}}},
                        {"values", {{"bufferView", addBufferView(doc, bytesOf(restoredValues))}}}}}});
  std::vector<uint32_t> everyIndex;
  for (size_t i = 0; i < n; ++i) everyIndex.push_back(uint32_t(i));
  spherePrimitive(doc)["attributes"]["NORMAL"] = addAccessor(
      doc, {{"componentType", 5126}, {"count", n}, {"type", "VEC3"},
            {"sparse", {{"count", n},
                        {"indices", {{"bufferView", addBufferView(doc, bytesOf(everyIndex))}, {"componentType", 5125}}},
                        {"values", {{"bufferView", addBufferView(doc, bytesOf(s.normals))}}}}}});
  const Image sparse = render(doc, "sparse");
  EXPECT_EQ(rmse(sparse, render(s.document, "sparse-float")), 0.0);

  json unordered = doc;  // sparse indices must increase
  std::swap(positionIndices[3], positionIndices[4]);
  const int badView = addBufferView(unordered, bytesOf(positionIndices));
  unordered["accessors"][int(spherePrimitive(unordered)["attributes"]["POSITION"])]["sparse"]["indices"]["bufferView"] = badView;
  try {
    loadGltf(GltfBuilder::write(unordered, tempDir("sparse-bad") + "/scene.gltf"));
    ADD_FAILURE() << "decreasing sparse indices were taken";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/sparse/indices"), std::string::npos) << e.what();
  }
}

// The sphere's positions, normals and indices through meshoptimizer's codecs, in a buffer of their own,
// their views pointing at a fallback buffer that holds no data (as gltfpack writes them).
json meshoptDocument(const SphereScene& s, bool truncate) {
  json doc = s.document;
  const size_t n = s.positions.size();
  doc["buffers"].push_back({{"byteLength", n * 24 + s.indices.size() * 4}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
  const int fallback = int(doc["buffers"].size()) - 1;
  std::vector<uint8_t> compressed;
  auto addStream = [&](std::vector<uint8_t> stream, size_t count, size_t stride, const char* mode, size_t fallbackOffset) {
    const size_t offset = compressed.size();
    if (truncate) stream.resize(stream.size() / 2);
    compressed.insert(compressed.end(), stream.begin(), stream.end());
    while (compressed.size() % 4) compressed.push_back(0);
    json view = {{"buffer", fallback}, {"byteOffset", fallbackOffset}, {"byteLength", count * stride},
                 {"extensions", {{"EXT_meshopt_compression", {{"buffer", -1}, {"byteOffset", offset}, {"byteLength", stream.size()},
                                                              {"byteStride", stride}, {"count", count}, {"mode", mode}}}}}};
    if (std::string(mode) == "ATTRIBUTES") view["byteStride"] = stride;
    doc["bufferViews"].push_back(view);
    return int(doc["bufferViews"].size()) - 1;
  };
  auto encodeVertices = [&](const std::vector<glm::vec3>& values) {
    std::vector<uint8_t> out(meshopt_encodeVertexBufferBound(values.size(), 12));
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), values.data(), values.size(), 12));
    return out;
  };
  std::vector<uint8_t> indexStream(meshopt_encodeIndexBufferBound(s.indices.size(), n));
  indexStream.resize(meshopt_encodeIndexBuffer(indexStream.data(), indexStream.size(), s.indices.data(), s.indices.size()));
  const int positions = addStream(encodeVertices(s.positions), n, 12, "ATTRIBUTES", 0);
  const int normals = addStream(encodeVertices(s.normals), n, 12, "ATTRIBUTES", n * 12);
  const int indices = addStream(indexStream, s.indices.size(), 4, "TRIANGLES", n * 24);
  doc["buffers"].push_back({{"uri", "data:application/octet-stream;base64," + base64(compressed)}, {"byteLength", compressed.size()}});
  for (int v : {positions, normals, indices})
    doc["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["buffer"] = doc["buffers"].size() - 1;
  json& prim = spherePrimitive(doc);
  prim["attributes"]["POSITION"] = addAccessor(doc, {{"bufferView", positions}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}});
  prim["attributes"]["NORMAL"] = addAccessor(doc, {{"bufferView", normals}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}});
  prim["indices"] = addAccessor(doc, {{"bufferView", indices}, {"componentType", 5125}, {"count", s.indices.size()}, {"type", "SCALAR"}});
  requireExtension(doc, "EXT_meshopt_compression");
  return doc;
}

// The codecs are lossless, but the index codec may rotate a triangle's corners (keeping its winding),
// which changes the last bits of its intersections: the images agree to 1e-6, not bit for bit.
TEST_F(Encodings, AMeshoptCompressedMeshRendersTheSameImage) {
  const SphereScene s = sphereScene();
  const Image original = render(s.document, "meshopt-float");
  EXPECT_LT(rmse(render(meshoptDocument(s, false), "meshopt"), original), 1e-6);
  EXPECT_LT(rmse(render(meshoptDocument(s, false), "meshopt-glb", true), original), 1e-6);
  try {
    loadGltf(GltfBuilder::write(meshoptDocument(s, true), tempDir("meshopt-truncated") + "/scene.gltf"));
    ADD_FAILURE() << "a truncated stream was taken";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/extensions/EXT_meshopt_compression: the compressed stream"), std::string::npos) << e.what();
  }
}

// The sphere through Draco (positions quantized to 16 bits, normals to 12), in a bufferView the
// primitive's extension names; its accessors keep only counts and types.
json dracoDocument(const SphereScene& s, bool corrupt) {
  const size_t faces = s.indices.size() / 3;
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(int(faces));
  const int position = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int normal = builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
  for (size_t f = 0; f < faces; ++f) {
    const uint32_t* t = &s.indices[3 * f];
    builder.SetAttributeValuesForFace(position, draco::FaceIndex(uint32_t(f)), &s.positions[t[0]], &s.positions[t[1]], &s.positions[t[2]]);
    builder.SetAttributeValuesForFace(normal, draco::FaceIndex(uint32_t(f)), &s.normals[t[0]], &s.normals[t[1]], &s.normals[t[2]]);
  }
  std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 16);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 12);
  draco::EncoderBuffer encoded;
  EXPECT_TRUE(encoder.EncodeMeshToBuffer(*mesh, &encoded).ok());
  std::vector<uint8_t> bytes(encoded.data(), encoded.data() + encoded.size());
  if (corrupt) bytes.resize(bytes.size() / 3);
  json doc = s.document;
  const int view = addBufferView(doc, bytes);
  json& prim = spherePrimitive(doc);
  const size_t points = mesh->num_points();
  prim["attributes"]["POSITION"] = addAccessor(doc, {{"componentType", 5126}, {"count", points}, {"type", "VEC3"}});
  prim["attributes"]["NORMAL"] = addAccessor(doc, {{"componentType", 5126}, {"count", points}, {"type", "VEC3"}});
  prim["indices"] = addAccessor(doc, {{"componentType", 5125}, {"count", s.indices.size()}, {"type", "SCALAR"}});
  prim["extensions"] = {{"KHR_draco_mesh_compression",
                         {{"bufferView", view},
                          {"attributes", {{"POSITION", mesh->attribute(position)->unique_id()},
                                          {"NORMAL", mesh->attribute(normal)->unique_id()}}}}}};
  requireExtension(doc, "KHR_draco_mesh_compression");
  return doc;
}

TEST_F(Encodings, ADracoCompressedMeshRendersTheFloatMesh) {
  const SphereScene s = sphereScene();
  expectSameImage(render(dracoDocument(s, false), "draco"), render(s.document, "draco-float"), 5e-3, "draco");
  try {
    loadGltf(GltfBuilder::write(dracoDocument(s, true), tempDir("draco-corrupt") + "/scene.gltf"));
    ADD_FAILURE() << "a truncated Draco stream was taken";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/meshes/1/primitives/0/extensions/KHR_draco_mesh_compression"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace manylight::test
