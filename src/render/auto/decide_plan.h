// --method auto on the device: the pilot, then the plan (auto_plan.h), for the render and for `explain`.
#pragma once
#include <nlohmann/json.hpp>

#include "render/auto/auto_plan.h"

namespace manylight {

// Runs the pilot (unless --pilot-lights 0 or the scene has no light) and plans the render from the
// scene's facts, the pilot's and the user's settings; `pilot` gets what was measured.
AutoPlan decidePlan(const RenderSettings& user, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                    PilotFacts& pilot);

// The pilot's measurements and the plan's decisions as the stats write them (method_stats.auto_pilot,
// method_stats.auto_plan).
nlohmann::json pilotJson(const PilotFacts& pilot);
nlohmann::json decisionsJson(const AutoPlan& plan);
// The candidates' table (method_stats.auto_candidates): null when the plan did not check them.
nlohmann::json candidatesJson(const AutoPlan& plan);

}  // namespace manylight
