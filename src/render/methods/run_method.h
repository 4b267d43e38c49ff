// Running a method: its plan from the settings (host only, so that what applies is known before any
// work), then its render, repeated as progressive iterations where the settings give a budget. Under
// --method auto the pilot and the plan come first, and the planned method runs with the user's options
// over the plan's.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/progressive.h"
#include "render/render_output.h"
#include "render/settings/render_settings.h"
#include "scene/gpu_scene.h"

namespace manylight {

// A method's plan, before it runs.
struct MethodPlan {
  RenderSettings settings;  // resolved: every default the method fills in is explicit (spp, clamp)
  GroupsRead read;          // the groups its pipeline read: the options that apply
  std::string stages;       // its passes in order, as `explain` prints them
  std::string stageDetails;  // a line per stage with what it runs with
  std::vector<std::string> unused;  // the options given that it does not read, each a warning
};

// Host only. Not for --method auto, whose plan needs its pilot on the device (runMethod, `explain`).
// UsageError where the settings contradict each other.
MethodPlan planMethod(const RenderSettings& settings, const SceneFeatures& scene);
// UsageError for --crop under the automatic plan: windows of one frame must share one plan.
void refuseAWindowToThePlan(const RenderSettings& settings);

struct MethodRun {
  RenderOutput output;
  RenderSettings ran;        // the settings that ran, resolved (under --method auto the plan's)
  GroupsRead read;           // the groups its pipeline read
  nlohmann::json settings;   // renderSettingsJson(ran, read); under --method auto also "auto": its plan
};

struct MethodCallbacks {
  ProgressFn progress;
  std::function<void(const std::string&)> log;  // the automatic plan's lines and its warnings
  IterationObserver observe;                    // after each progressive iteration
};

MethodRun runMethod(const RenderSettings& settings, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                    const MethodCallbacks& callbacks = {});

}  // namespace manylight
