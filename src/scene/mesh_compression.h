// Decoders for the compressed meshes glTF files carry: EXT_meshopt_compression buffer views
// (meshoptimizer) and KHR_draco_mesh_compression primitives (Draco). Each takes the compressed bytes and
// the sizes the file declares, checks what it decodes against them, and throws CompressionError with
// what went wrong; the loader adds the file and the element.
#pragma once
#include <glm/glm.hpp>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace manylight {

struct CompressionError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An EXT_meshopt_compression buffer view, as its extension object declares it.
struct MeshoptStream {
  enum class Mode { Attributes, Triangles, Indices };
  enum class Filter { None, Octahedral, Quaternion, Exponential };
  Mode mode = Mode::Attributes;
  Filter filter = Filter::None;
  size_t count = 0;   // elements (vertices or indices)
  size_t stride = 0;  // bytes per element
};

// Mode and filter by their names in the extension ("ATTRIBUTES", "OCTAHEDRAL", ...); false if unknown.
bool parseMeshoptMode(const std::string& name, MeshoptStream::Mode& mode);
bool parseMeshoptFilter(const std::string& name, MeshoptStream::Filter& filter);

// count * stride bytes of decoded (and unfiltered) data. The stream's declared sizes must fit the
// extension's rules (stride a multiple of 4 up to 256 for attributes, 2 or 4 for indices, a filter's
// own stride) and the compressed bytes must decode to exactly them.
std::vector<uint8_t> decodeMeshopt(const MeshoptStream& stream, const uint8_t* compressed, size_t compressedBytes);

// A Draco-decoded primitive: each attribute the extension maps (by its glTF name) as vec4s per vertex
// (missing components 0), and the triangle list.
struct DracoPrimitive {
  size_t vertexCount = 0;
  std::map<std::string, std::vector<glm::vec4>> attributes;
  std::vector<uint32_t> indices;
};

// Decodes a Draco mesh; `attributeIds` maps glTF attribute names to the Draco attributes' unique ids.
// Refuses point clouds, ids the mesh lacks, and more than maxVertices vertices.
DracoPrimitive decodeDraco(const uint8_t* compressed, size_t compressedBytes,
                           const std::map<std::string, int>& attributeIds, size_t maxVertices);

}  // namespace manylight
