#include "render/methods/run_method.h"

#include "render/auto/decide_plan.h"
#include "render/many_light/pipeline.h"
#include "render/pt/path_tracer.h"

namespace manylight {
namespace {

PathTracerPlan pathTracerPlan(const RenderSettings& s, const SceneFeatures& scene) {
  return planPathTracer(s.frame, s.pathTracer, scene, s.iteration);
}

ManyLightPlan manyLightPlan(const RenderSettings& s, const SceneFeatures& scene, GroupsRead& read) {
  return planManyLight(s.frame, SettingsView(s.manyLight, read), scene, s.iteration);
}

// One render of the settings as they are (an iteration's seeds and state included).
RenderOutput renderOnce(const RenderSettings& s, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                        const ProgressFn& progress) {
  if (s.method == Method::PathTracer) return renderPathTraced(ctx, pipelines, scene, pathTracerPlan(s, scene.features), progress);
  GroupsRead read;
  return renderManyLight(ctx, pipelines, scene, manyLightPlan(s, scene.features, read), progress);
}

// Iteration i of a progressive render: its own seeds (the pixels', the light paths', the clusters', the
// light tree's), and the state that continues the first iteration's pixel sequence.
RenderSettings iterationSettings(const RenderSettings& s, uint32_t i) {
  RenderSettings it = s;
  it.frame.seed = iterationSeed(s.frame.seed, i);
  it.manyLight.rowColumn.choiceSeed = iterationSeed(s.manyLight.rowColumn.choiceSeed, i);
  it.manyLight.lightTree.choiceSeed = iterationSeed(s.manyLight.lightTree.choiceSeed, i);
  it.iteration = ProgressiveIteration{i, s.frame.seed};
  return it;
}

// A planned method (not auto): a render, or its iterations under the settings' budget.
MethodRun runPlanned(const MethodPlan& plan, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                     const MethodCallbacks& callbacks) {
  MethodRun run;
  run.ran = plan.settings;
  run.read = plan.read;
  const ProgressiveBudget budget = progressiveBudget(plan.settings.progressive);
  if (budget.progressive()) {
    IterationsRun iterations = renderIterations(
        budget,
        [&](uint32_t i) { return renderOnce(iterationSettings(plan.settings, i), ctx, pipelines, scene, {}); },
        callbacks.progress, callbacks.observe);
    run.output = std::move(iterations.output);
    run.ran.progressive.iterations = iterations.iterations;
  } else {
    run.output = renderOnce(plan.settings, ctx, pipelines, scene, callbacks.progress);
  }
  run.settings = renderSettingsJson(run.ran, run.read);
  return run;
}

MethodRun runAutomatic(const RenderSettings& user, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                       const MethodCallbacks& callbacks) {
  refuseAWindowToThePlan(user);
  if (callbacks.progress) callbacks.progress(0, passName(Pass::AutoPilot));
  PilotFacts pilot;
  AutoPlan plan = decidePlan(user, ctx, pipelines, scene, pilot);
  const MethodPlan planned = planMethod(plan.settings, scene.features);
  if (callbacks.log) {
    callbacks.log(describeAutoPlan(plan, planned.settings, planned.read));
    GroupsRead read = planned.read;
    read.insert(AutoPlanSettings::kGroup);  // the plan's own options applied to the plan
    const std::string what = std::string("--method ") + methodName(plan.settings.method) + ", the plan's method";
    for (const std::string& w : unusedOptionWarnings(plan.settings, read, what)) callbacks.log("warning: " + w + "\n");
  }
  MethodRun run = runPlanned(planned, ctx, pipelines, scene, callbacks);
  if (pilot.ran) {
    run.output.passes.insert(run.output.passes.begin(), PassTiming{passName(Pass::AutoPilot), pilot.gpuMs, pilot.submissions, 1});
    run.output.wallMs += pilot.wallMs;
  }
  run.output.methodStats["auto_plan"] = decisionsJson(plan);
  if (!plan.candidates.empty()) run.output.methodStats["auto_candidates"] = candidatesJson(plan);
  run.output.methodStats[passName(Pass::AutoPilot)] = pilotJson(pilot);
  GroupsRead autoGroup = {AutoPlanSettings::kGroup};
  run.settings["auto"] = renderSettingsJson(user, autoGroup);
  run.settings["auto"]["plan"] = formatRenderArguments(planned.settings, planned.read);
  return run;
}

}  // namespace

void refuseAWindowToThePlan(const RenderSettings& settings) {
  if (settings.frame.crop)
    throw UsageError("--crop with --method auto: the plan's choices follow its pilot's timings, so windows of one "
                     "frame could be rendered with different settings; plan the whole frame once (manylight explain "
                     "prints the render options the plan runs) and give every window those options");
}

MethodPlan planMethod(const RenderSettings& settings, const SceneFeatures& scene) {
  MethodPlan p;
  p.settings = settings;
  p.read = groupsEveryMethodReads();
  switch (settings.method) {
    case Method::PathTracer: {
      p.read.insert(PathTracerSettings::kGroup);
      const PathTracerPlan plan = pathTracerPlan(settings, scene);
      p.settings.frame.samplesPerPixel = plan.samplesPerPixel;
      p.stages = describePlan(plan);
      p.stageDetails = "  " + p.stages + "\n";
      break;
    }
    case Method::Vpl:
    case Method::Vsl:
    case Method::RowColumn:
    case Method::Lightcuts:
    case Method::StochasticLightcuts: {
      const ManyLightPlan plan = manyLightPlan(settings, scene, p.read);
      p.settings.frame.samplesPerPixel = plan.samplesPerPixel;
      if (p.read.count(ClampSettings::kGroup)) p.settings.manyLight.clamp.clamp = plan.clamp;
      p.stages = describePlan(plan);
      p.stageDetails = describeStages(plan);
      break;
    }
    case Method::Auto:
      refuseAWindowToThePlan(settings);
      // The plan reads the user's settings, and what of them the planned method does not read is only
      // known once it is planned (runMethod, explain): nothing is unused yet.
      p.stages = "the pilot, then the planned method's";
      return p;
  }
  p.unused = unusedOptionWarnings(settings, p.read, std::string("--method ") + methodName(settings.method));
  return p;
}

MethodRun runMethod(const RenderSettings& settings, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                    const MethodCallbacks& callbacks) {
  const uint64_t submissionsBefore = ctx.submissions, waitsBefore = ctx.hostWaits;
  specialiseShaders(scene, settings.shaders.specialised);
  MethodRun run = settings.method == Method::Auto
                      ? runAutomatic(settings, ctx, pipelines, scene, callbacks)
                      : runPlanned(planMethod(settings, scene.features), ctx, pipelines, scene, callbacks);
  run.output.submissions = ctx.submissions - submissionsBefore;
  run.output.hostWaits = ctx.hostWaits - waitsBefore;
  return run;
}

}  // namespace manylight
