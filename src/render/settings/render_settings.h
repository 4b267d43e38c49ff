// Everything a render runs with, typed: the method (a preset of the settings), the settings every method
// reads, and each method family's groups. One option table covers it all (options.h), so the command line,
// --help, the settings JSON, the EXR header and the printed plan all come from these fields.
#pragma once
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "render/frame_settings.h"
#include "render/many_light/settings.h"
#include "render/pt/path_tracer.h"
#include "render/settings_view.h"

namespace manylight {

// The methods as the command line names them. pt is the path tracer; vpl, vsl and mrcs are presets of the
// many-light pipeline (many_light/presets.h); auto plans one of them from the scene and a pilot.
enum class Method { Auto, PathTracer, Vpl, Vsl, RowColumn, Lightcuts, StochasticLightcuts };

struct MethodName {
  Method method;
  const char* name;     // the --method value
  const char* summary;  // one line, for --help
};
const std::vector<MethodName>& methodNames();
const char* methodName(Method method);
bool isManyLight(Method method);

// The automatic plan's own settings (render/auto reads them).
struct AutoPlanSettings {
  static constexpr const char* kGroup = "automatic plan";
  // Light-path vertices of the pilot (and VPLs of its clamping image); 0: decide from the scene file alone.
  uint32_t pilotLights = 2048;
  // Compensate clamped VPLs when the pilot says clamping removes more than this share of the energy.
  double compensationShare = 0.05;
  static const OptionTable<AutoPlanSettings>& options();
};

struct RenderSettings {
  static constexpr const char* kMethodGroup = "method";
  static constexpr const char* kMethodOption = "--method";

  Method method = Method::Auto;
  FrameSettings frame;
  ProgressiveSettings progressive;
  ShaderSettings shaders;
  PathTracerSettings pathTracer;
  ManyLightSettings manyLight;
  AutoPlanSettings autoPlan;

  // Not options. The iteration a progressive render is in (set by its iterations).
  std::optional<ProgressiveIteration> iteration;
  // The options the user gave, by name: the automatic plan follows them instead of deciding.
  std::set<std::string> given;

  // --method, then every group's options, in the order --help lists them.
  static const OptionTable<RenderSettings>& options();
};

// The settings of `method` with every other field at its default.
RenderSettings presetSettings(Method method);

// Settings from options given (argv split against RenderSettings::options()): the method's preset, then
// each option given over it; `given` records their names. `defaults` holds a command's own defaults
// (a sweep's 128 x 128).
RenderSettings parseRenderSettings(const ArgumentList& args, const RenderSettings& defaults = {});
// Records in settings.given the render options among those given (a command's arguments hold its own too).
void recordGivenOptions(const ArgumentList& args, RenderSettings& settings);
// The same from one string ("--method vpl --lights 256"): tests, bench cases.
RenderSettings parseRenderSettings(const std::string& args);

// The groups every method reads, whatever it plans: the method, the image, progressive budgets, shaders.
GroupsRead groupsEveryMethodReads();

// The settings as a command line that renders them again: --method, then every option of the groups
// read (all where empty) that differs from the method's preset. parse -> format -> parse is the identity.
std::string formatRenderArguments(const RenderSettings& settings, const GroupsRead& read = {});
// {"method": "vpl", "lights": 4096, ...}: every option of the groups read (all where empty).
nlohmann::json renderSettingsJson(const RenderSettings& settings, const GroupsRead& read = {});

// "--lights does not apply to --method pt; ignored": one line for each option the user gave whose
// group the render did not read.
std::vector<std::string> unusedOptionWarnings(const RenderSettings& settings, const GroupsRead& read,
                                              const std::string& what);

}  // namespace manylight
