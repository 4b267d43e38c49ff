#include "render/auto/decide_plan.h"

#include <cmath>

#include "render/many_light/pipeline.h"

namespace manylight {
namespace {

// The c the planned point lights would be clamped at: the user's, or the automatic one for their count.
float plannedClamp(const RenderSettings& user, const GpuScene& scene) {
  FrameSettings frame = user.frame;
  frame.samplesPerPixel.reset();  // the path tracer's, perhaps: not what a clamp depends on
  ManyLightSettings points = user.manyLight;
  points.model.model = LightModel::Points;
  points.selection.selection = LightSelection::All;
  GroupsRead read;
  return clampValue(planManyLight(frame, SettingsView(points, read), scene.features, user.iteration), scene.summary);
}

}  // namespace

nlohmann::json pilotJson(const PilotFacts& pilot) {
  if (!pilot.ran) return nullptr;
  auto measuredOrNull = [](double share) { return share < 0 ? nlohmann::json(nullptr) : nlohmann::json(share); };
  return {{"vertices", pilot.paths.vertices},
          {"glossy_indirect_share", pilot.paths.glossyIndirectShare},
          {"glossy_lit_share", pilot.paths.glossyLitShare},
          {"indirect_to_direct", pilot.paths.indirectToDirect},
          {"glossy_pixel_share", pilot.paths.glossyPixelShare},
          {"path_tracer_rel_mse_per_sample", pilot.pathTracer.relMsePerSample},
          {"path_tracer_ms_per_pixel_sample", pilot.pathTracer.msPerPixelSample},
          {"shadow_map_error_share", measuredOrNull(pilot.shadowMapErrorShare)},
          {"clamp_removed_share", measuredOrNull(pilot.clampRemovedShare)},
          {"wall_ms", pilot.wallMs}};
}

nlohmann::json decisionsJson(const AutoPlan& plan) {
  nlohmann::json lines = nlohmann::json::array();
  for (const PlanDecision& d : plan.decisions) lines.push_back(d.topic + ": " + d.choice + ", because " + d.reason);
  return lines;
}

AutoPlan decidePlan(const RenderSettings& user, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                    PilotFacts& pilot) {
  const uint32_t lights = user.autoPlan.pilotLights, seed = user.frame.seed;
  const uint32_t width = user.frame.width, height = user.frame.height;
  if (lights == 0 || scene.features.lights() == 0) return planRender(scene.features, pilot, user);
  pilot.ran = true;
  pilot.paths = measureTransport(ctx, pipelines, scene, lights, width, height, seed, pilot);
  AutoPlan plan = planRender(scene.features, pilot, user);
  if (pilot.paths.vertices == 0) return plan;
  // Clamping is measured at the render's clamp where the plan clamps point lights, else unclamped.
  const float clamp = plan.clampedPointLights ? plannedClamp(user, scene) : INFINITY;
  measureVirtualLights(ctx, pipelines, scene, lights, clamp, user.manyLight.shadowMaps.size, width, height, seed, pilot);
  if (!plan.clampedPointLights) pilot.clampRemovedShare = -1;  // not what the render would clamp
  pilot.pathTracer = measurePathTracer(ctx, pipelines, scene, width, height, seed, pilot);
  return planRender(scene.features, pilot, user);
}

}  // namespace manylight
