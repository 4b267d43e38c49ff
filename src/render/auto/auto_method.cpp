// --method auto in the method table (the default): the scene's analysis and a pilot choose the method and
// its settings (auto_plan.h), the plan is printed with a reason for each decision, then the chosen method
// renders. Every decision can be overridden: options given on the command line win over the plan's, and
// --method NAME skips the plan altogether.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "render/auto/auto_method.h"
#include "render/many_light/instant_radiosity.h"
#include "render/progressive.h"

namespace manylight {

PlanRequest planRequest(const ParsedOptions& options, uint32_t width, uint32_t height) {
  PlanRequest request;
  request.width = width;
  request.height = height;
  request.samplesPerPixel = options.has("--spp") ? options.integer("--spp", 1, 1024) : 1;
  request.shadowMapSize = options.integer("--shadow-map-size", 2, 1024);
  request.visibilityGiven = options.has("--visibility");
  request.methodGiven = options.has("--light-model");
  request.lights = options.integer("--lights", 1, 1u << 24);
  if (options.has("--light-model")) request.lightModel = options.choice("--light-model", {"vpl", "vsl"});
  request.compensate = options.has("--compensate");
  request.clampOff = options.text("--clamp") == "off";
  request.compensationShare = options.number("--compensation-share", 0, 1);
  return request;
}

namespace {

uint32_t pilotLights(const ParsedOptions& options) { return options.integer("--pilot-lights", 0, 1u << 20); }

// The c the planned point lights would be clamped at: the user's, or the automatic one for their count.
float plannedClamp(const ParsedOptions& options, const GpuScene& scene) {
  InstantRadiositySettings settings = instantRadiositySettings(options);
  return effectiveClampValue(settings, scene.summary);
}

nlohmann::json pilotJson(const PilotFacts& pilot) {
  if (!pilot.ran) return nullptr;
  return {{"vertices", pilot.paths.vertices},
          {"glossy_indirect_share", pilot.paths.glossyIndirectShare},
          {"glossy_lit_share", pilot.paths.glossyLitShare},
          {"indirect_to_direct", pilot.paths.indirectToDirect},
          {"glossy_pixel_share", pilot.paths.glossyPixelShare},
          {"path_tracer_rel_mse_per_sample", pilot.pathTracer.relMsePerSample},
          {"path_tracer_ms_per_pixel_sample", pilot.pathTracer.msPerPixelSample},
          {"shadow_map_error_share", pilot.shadowMapErrorShare < 0 ? nlohmann::json(nullptr) : nlohmann::json(pilot.shadowMapErrorShare)},
          {"clamp_removed_share", pilot.clampRemovedShare < 0 ? nlohmann::json(nullptr) : nlohmann::json(pilot.clampRemovedShare)},
          {"wall_ms", pilot.wallMs}};
}

nlohmann::json decisionsJson(const AutoPlan& plan) {
  nlohmann::json lines = nlohmann::json::array();
  for (const PlanDecision& d : plan.decisions) lines.push_back(d.topic + ": " + d.choice + ", because " + d.reason);
  return lines;
}

MethodRun runAutomatic(const ParsedOptions& options, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                       uint32_t width, uint32_t height, const ProgressFn& progress) {
  PilotFacts pilot;
  AutoPlan plan = decidePlan(options, ctx, pipelines, scene, width, height, pilot);
  fprintf(stderr, "%s", describeAutoPlan(plan).c_str());
  // The plan consumed its own options, --light-model and --compensate; every other option given overrides
  // the plan's.
  std::vector<std::string> consumed = {"--method", "--light-model", "--compensate"};
  for (const OptionSpec& o : automaticMethod().options) consumed.push_back(o.name);
  ParsedOptions planned = parseMethodArgs(plan.args).overriddenBy(options.without(consumed));
  for (const std::string& warning : validateMethodOptions(plan.method, planned))
    fprintf(stderr, "manylight: warning: %s\n", warning.c_str());
  MethodRun run = runIterations(findMethod(plan.method), planned, ctx, pipelines, scene, width, height, progress);
  if (pilot.ran) {
    run.output.passes.insert(run.output.passes.begin(), PassTiming{"auto_pilot", pilot.gpuMs, pilot.submissions, 1});
    run.output.wallMs += pilot.wallMs;
  }
  run.output.methodStats["auto_plan"] = decisionsJson(plan);
  run.output.methodStats["auto_pilot"] = pilotJson(pilot);
  run.settings["auto"] = {{"plan", plan.args},
                          {"pilot_lights", pilotLights(options)},
                          {"compensation_share", options.number("--compensation-share", 0, 1)}};
  return run;
}

std::vector<std::string> everyOtherMethodsOptions() {
  std::vector<std::string> names;
  for (const MethodEntry* m : {&pathTracerMethod(), &instantRadiosityMethod(), &sphericalLightsMethod(), &rowColumnMethod()})
    for (const OptionSpec& o : m->options) names.push_back(o.name);
  return names;
}

}  // namespace

AutoPlan decidePlan(const ParsedOptions& options, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                    uint32_t width, uint32_t height, PilotFacts& pilot) {
  const PlanRequest request = planRequest(options, width, height);
  const uint32_t lights = pilotLights(options), seed = options.integer("--seed", 0, UINT32_MAX);
  if (lights == 0 || scene.features.lights() == 0) return planRender(scene.features, pilot, request);
  pilot.ran = true;
  pilot.paths = measureTransport(ctx, pipelines, scene, lights, width, height, seed, pilot);
  AutoPlan plan = planRender(scene.features, pilot, request);
  if (pilot.paths.vertices == 0) return plan;
  // Clamping is measured at the render's clamp where the plan clamps point lights, else unclamped.
  const float clamp = plan.clampedPointLights ? plannedClamp(options, scene) : INFINITY;
  measureVirtualLights(ctx, pipelines, scene, lights, clamp, request.shadowMapSize, width, height, seed, pilot);
  if (!plan.clampedPointLights) pilot.clampRemovedShare = -1;  // not what the render would clamp
  pilot.pathTracer = measurePathTracer(ctx, pipelines, scene, width, height, seed, pilot);
  return planRender(scene.features, pilot, request);
}

const MethodEntry& automaticMethod() {
  static const MethodEntry entry{
      "auto",
      "the scene's analysis and a pilot choose the method and its settings, printed with their reasons",
      {{"--pilot-lights", "N", std::to_string(kDefaultPilotLights),
        "light-path vertices of the pilot (and VPLs of its clamping image); 0 = decide from the scene file alone"},
       {"--compensation-share", "S", std::to_string(kDefaultCompensationShare).substr(0, 4),
        "compensate clamped VPLs when the pilot says clamping removes more than this share of the energy"}},
      [](const ParsedOptions& options) {
        planRequest(options, 1, 1);
        return nlohmann::json{{"method", "auto"}, {"pilot_lights", pilotLights(options)}};
      },
      runAutomatic,
      {},
      {{"tiny", "cornell-auto", "cornell-box.gltf", "--method auto --lights 256 --pilot-lights 256 --width 32 --height 32"},
       {"standard", "kitchen-auto-4k", "kitchen.gltf", "--method auto --lights 4096 --width 256 --height 256"}},
      everyOtherMethodsOptions(),
  };
  return entry;
}

}  // namespace manylight
