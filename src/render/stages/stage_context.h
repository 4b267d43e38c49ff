// What every stage of a many-light render works with: the device, its pipelines, the scene, the one
// runner that records every pass into bounded submissions, and the render's counters.
#pragma once
#include "gpu_scene.h"
#include "pass_runner.h"
#include "programs.h"
#include "render_common.h"

namespace manylight {

struct StageContext {
  VulkanContext& ctx;
  PipelineLibrary& pipelines;
  GpuScene& scene;
  PassRunner& runner;
  CounterBuffer& counters;
};

}  // namespace manylight
