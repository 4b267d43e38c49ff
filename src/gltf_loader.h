// glTF 2.0 (.gltf with external or data-URI buffers, and .glb) -> Scene. Errors throw SceneError naming
// the file and the JSON pointer of the offending element.
#pragma once
#include <string>

#include "scene.h"

namespace manylight {

struct SceneLoadOptions {
  int camera = -1;  // index into the file's cameras; -1 = the first camera met in the scene's node tree
};

Scene loadGltf(const std::string& path, const SceneLoadOptions& options = {});

}  // namespace manylight
