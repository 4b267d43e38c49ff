// What every stage of a many-light render works with: the device, its pipelines, the scene, the one
// runner that records every pass into bounded submissions, and the render's counters.
#pragma once
#include "scene/gpu_scene.h"
#include "gpu/pass_runner.h"
#include "gpu/programs.h"
#include "render/render_common.h"

namespace manylight {

struct StageContext {
  VulkanContext& ctx;
  PipelineLibrary& pipelines;
  GpuScene& scene;
  PassRunner& runner;
  CounterBuffer& counters;
};

}  // namespace manylight
