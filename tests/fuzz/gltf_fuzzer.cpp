// libFuzzer target: a glTF file (JSON or .glb, told by its magic) through the loader and then through
// everything uploadScene builds on the host from it (BVH, triangle order, light list, textures). A file
// may be refused (SceneError); any other exception, a crash or a sanitizer report is a bug. Built with
// -DMANYLIGHT_FUZZ=ON and clang (tools/run-sanitizers.sh); the seed corpus is tools/make_fuzz_corpus.py's.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  // A folder that does not exist: external URIs resolve to missing files, never to this machine's.
  const bool binary = size >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const std::string name = binary ? "/nonexistent-fuzz-folder/input.glb" : "/nonexistent-fuzz-folder/input.gltf";
  try {
    manylight::SceneLoadOptions options;
    options.maxAccessorElements = 1 << 20;  // within libFuzzer's memory limit, whatever the counts say
    manylight::Scene scene = manylight::loadGltfFromMemory(bytes, name, options);
    manylight::HostSceneData host = manylight::prepareSceneData(scene);
    if (host.bvh.nodes.empty() || host.ordered.size() != scene.triangles.size()) __builtin_trap();
  } catch (const manylight::SceneError&) {
  }
  return 0;
}
