// glTF 2.0 (.gltf with external or data-URI buffers, and .glb) -> Scene. Errors throw SceneError naming
// the file and the JSON pointer of the offending element.
#pragma once
#include <optional>
#include <string>

#include "scene/scene.h"

namespace manylight {

// A camera given on the command line: it overrides the file's (lookFrom and lookAt together, in the
// file's world space), or only its field of view.
struct ViewOptions {
  std::optional<glm::vec3> lookFrom, lookAt, up;
  std::optional<float> fovDegrees;
};

struct SceneLoadOptions {
  int camera = -1;  // index into the file's cameras; -1 = the first camera met in the scene's node tree
  // Buffer and image URIs may name only files inside the scene's folder (no "..", no absolute paths, no
  // scheme but data:) unless this is set: a scene file must not read the rest of the machine.
  bool allowOutsideFiles = false;
  // Elements one accessor may have (never more than the loader's own limit, 2^28). The fuzzer lowers it:
  // an accessor without a buffer view is that many zeros, gigabytes from a few bytes of input.
  size_t maxAccessorElements = size_t(1) << 28;
  EnvironmentOptions environment;  // an environment light to light the scene with, if given
  ViewOptions view;
};

Scene loadGltf(const std::string& path, const SceneLoadOptions& options = {});

// The same from a file's content (the fuzzer): `name` stands for the file in messages, and relative URIs
// resolve against its folder. A .glb is told by its magic.
Scene loadGltfFromMemory(const std::string& bytes, const std::string& name, const SceneLoadOptions& options = {});

}  // namespace manylight
