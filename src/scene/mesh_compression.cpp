#include "scene/mesh_compression.h"

#include <draco/compression/decode.h>
#include <meshoptimizer.h>

#include <memory>

namespace manylight {

bool parseMeshoptMode(const std::string& name, MeshoptStream::Mode& mode) {
  if (name == "ATTRIBUTES") mode = MeshoptStream::Mode::Attributes;
  else if (name == "TRIANGLES") mode = MeshoptStream::Mode::Triangles;
  else if (name == "INDICES") mode = MeshoptStream::Mode::Indices;
  else return false;
  return true;
}

bool parseMeshoptFilter(const std::string& name, MeshoptStream::Filter& filter) {
  if (name == "NONE") filter = MeshoptStream::Filter::None;
  else if (name == "OCTAHEDRAL") filter = MeshoptStream::Filter::Octahedral;
  else if (name == "QUATERNION") filter = MeshoptStream::Filter::Quaternion;
  else if (name == "EXPONENTIAL") filter = MeshoptStream::Filter::Exponential;
  else return false;
  return true;
}

namespace {

// The extension's rules on strides: what the decoders and filters assume of their output.
void checkMeshoptStride(const MeshoptStream& s) {
  using Mode = MeshoptStream::Mode;
  using Filter = MeshoptStream::Filter;
  const std::string stride = "byteStride " + std::to_string(s.stride);
  if (s.mode == Mode::Attributes) {
    if (s.stride == 0 || s.stride % 4 || s.stride > 256) throw CompressionError(stride + ": attributes need a multiple of 4 up to 256");
  } else if (s.stride != 2 && s.stride != 4) {
    throw CompressionError(stride + ": indices need 2 or 4");
  }
  if (s.mode == Mode::Triangles && s.count % 3) throw CompressionError("TRIANGLES with a count that is not a multiple of 3");
  if (s.filter != Filter::None && s.mode != Mode::Attributes) throw CompressionError("a filter on indices");
  if (s.filter == Filter::Octahedral && s.stride != 4 && s.stride != 8) throw CompressionError(stride + ": OCTAHEDRAL needs 4 or 8");
  if (s.filter == Filter::Quaternion && s.stride != 8) throw CompressionError(stride + ": QUATERNION needs 8");
}

void applyMeshoptFilter(const MeshoptStream& s, std::vector<uint8_t>& data) {
  switch (s.filter) {
    case MeshoptStream::Filter::None: break;
    case MeshoptStream::Filter::Octahedral: meshopt_decodeFilterOct(data.data(), s.count, s.stride); break;
    case MeshoptStream::Filter::Quaternion: meshopt_decodeFilterQuat(data.data(), s.count, s.stride); break;
    case MeshoptStream::Filter::Exponential: meshopt_decodeFilterExp(data.data(), s.count, s.stride); break;
  }
}

}  // namespace

// meshoptimizer's codecs write at least 2 bits for every 16 bytes of a vertex stream (64x) and a byte
// for every triangle or index: a stream that declares more than this many bytes per compressed byte
// is corrupt, and is refused before its output is allocated.
constexpr size_t kMaxMeshoptExpansion = 128;

std::vector<uint8_t> decodeMeshopt(const MeshoptStream& s, const uint8_t* compressed, size_t compressedBytes) {
  checkMeshoptStride(s);
  const size_t decodedBytes = s.count * s.stride;  // the caller bounds count, and stride <= 256
  if (decodedBytes > kMaxMeshoptExpansion * compressedBytes + 4096)
    throw CompressionError(std::to_string(s.count) + " elements of " + std::to_string(s.stride) + " bytes from " +
                           std::to_string(compressedBytes) + " compressed bytes: more than the codecs can encode in them");
  std::vector<uint8_t> out(decodedBytes);
  int rc = 0;
  switch (s.mode) {
    case MeshoptStream::Mode::Attributes: rc = meshopt_decodeVertexBuffer(out.data(), s.count, s.stride, compressed, compressedBytes); break;
    case MeshoptStream::Mode::Triangles: rc = meshopt_decodeIndexBuffer(out.data(), s.count, s.stride, compressed, compressedBytes); break;
    case MeshoptStream::Mode::Indices: rc = meshopt_decodeIndexSequence(out.data(), s.count, s.stride, compressed, compressedBytes); break;
  }
  if (rc != 0)
    throw CompressionError("the compressed stream (" + std::to_string(compressedBytes) + " bytes) does not decode to " +
                           std::to_string(s.count) + " elements of " + std::to_string(s.stride) +
                           " bytes: truncated or corrupt (meshoptimizer error " + std::to_string(rc) + ")");
  applyMeshoptFilter(s, out);
  return out;
}

DracoPrimitive decodeDraco(const uint8_t* compressed, size_t compressedBytes, const std::map<std::string, int>& attributeIds,
                           size_t maxVertices) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(compressed), compressedBytes);
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) throw CompressionError("not a Draco stream: " + type.status().error_msg_string());
  if (type.value() != draco::TRIANGULAR_MESH) throw CompressionError("a Draco point cloud, not a triangle mesh");
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) throw CompressionError("the Draco stream does not decode: " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  DracoPrimitive out;
  out.vertexCount = mesh->num_points();
  if (out.vertexCount > maxVertices)
    throw CompressionError(std::to_string(out.vertexCount) + " decoded vertices exceed the limit of " + std::to_string(maxVertices));
  for (const auto& [name, id] : attributeIds) {
    const draco::PointAttribute* attribute = id < 0 ? nullptr : mesh->GetAttributeByUniqueId(uint32_t(id));
    if (!attribute) throw CompressionError("attribute " + name + ": the Draco mesh has no attribute of id " + std::to_string(id));
    if (attribute->num_components() < 1 || attribute->num_components() > 4)
      throw CompressionError("attribute " + name + ": " + std::to_string(attribute->num_components()) + " components");
    std::vector<glm::vec4>& values = out.attributes[name];
    values.assign(out.vertexCount, glm::vec4(0));
    for (draco::PointIndex p(0); p < mesh->num_points(); ++p) {
      float v[4] = {0, 0, 0, 0};
      if (!attribute->ConvertValue<float>(attribute->mapped_index(p), attribute->num_components(), v))
        throw CompressionError("attribute " + name + ": values that do not convert to float");
      values[p.value()] = glm::vec4(v[0], v[1], v[2], v[3]);
    }
  }
  out.indices.reserve(size_t(mesh->num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
    for (int k = 0; k < 3; ++k) out.indices.push_back(mesh->face(f)[k].value());
  return out;
}

}  // namespace manylight
