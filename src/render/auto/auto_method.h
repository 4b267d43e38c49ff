// --method auto: the plan with its pilot, for the method's run and for `manylight explain`.
#pragma once
#include "render/auto/auto_plan.h"
#include "render/methods.h"

namespace manylight {

// What the options ask of the plan of a width x height render.
PlanRequest planRequest(const ParsedOptions& options, uint32_t width, uint32_t height);

// Runs the pilot (unless --pilot-lights 0 or the scene has no light) and plans the render of width x height
// from the scene's facts, the pilot's and the options given; `pilot` gets what was measured.
AutoPlan decidePlan(const ParsedOptions& options, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                    uint32_t width, uint32_t height, PilotFacts& pilot);

}  // namespace manylight
