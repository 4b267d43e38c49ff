// `manylight watch`: render, then re-render whenever a shader source or the scene file changes, from
// shaders compiled at run time. A header change rebuilds exactly the passes that include it (their
// include graph); a shader that does not compile, or a scene that does not load, is reported and the last
// good one kept, and the loop waits for the next change. A change during a render abandons it at its next
// submission. Ctrl-C ends it with the device idle.
#pragma once
#include <filesystem>
#include <functional>
#include <string>

#include "gpu/programs.h"
#include "render/methods/run_method.h"
#include "scene/gltf_loader.h"

namespace manylight {

struct WatchSession {
  RenderSettings settings;  // as `render` takes them
  MethodCallbacks callbacks;
  std::filesystem::path scenePath, shaderFolder;
  SceneLoadOptions load;
  VulkanContext* ctx = nullptr;
  PipelineLibrary* pipelines = nullptr;
  // Writes the EXR (and the PNG and stats when asked for) of a finished render.
  std::function<void(const Scene&, const GpuScene&, const MethodRun&)> writeOutputs;
};

// Renders `scene`, then watches until Ctrl-C; returns the exit code.
int watchLoop(WatchSession& session, Scene scene);

}  // namespace manylight
