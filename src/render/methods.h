// The rendering methods as the command line names them, in one table: each method's name, its options,
// how it turns them into settings, how it runs, its sweep ladders and its bench cases. A new method is
// one entry (a function in its own folder, render/<method>/) and one line in methodRegistry().
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/cli_options.h"
#include "scene/gpu_scene.h"
#include "render/render_output.h"

namespace manylight {

struct MethodRun {
  RenderOutput output;
  nlohmann::json settings;  // the method and every setting it ran with, for stats and EXR headers
};

// One render of a sweep: `args` are render options ("--method vpl --lights 256 --clamp off").
struct MethodSetting {
  std::string curve;  // one curve per method variant: "pt", "vpl clamp=auto", ...
  std::string label;  // the setting on that curve: "64 spp", "4096 VPLs"
  std::string args;
};

// A sweep ladder, cheapest first on each of its curves, asked for by name (`sweep --methods NAME,...`).
struct MethodLadder {
  std::string name;  // "pt", "vpl", "vpl-compensated"
  std::vector<MethodSetting> settings;
};

struct MethodBenchCase {
  std::string suite;  // "tiny", "standard", "gpu" (bench.cpp describes them)
  std::string name;
  std::string scene;  // file name under scenes/
  std::string args;   // render options, --method included
};

using MethodRunner = std::function<MethodRun(const ParsedOptions& options, VulkanContext& ctx,
                                             PipelineLibrary& pipelines, GpuScene& scene, uint32_t width,
                                             uint32_t height, const ProgressFn& progress)>;

struct MethodEntry {
  std::string name;     // the --method value
  std::string summary;  // one line, for --method's help
  std::vector<OptionSpec> options;  // its own options (their help is shown prefixed "name:")
  // Parses and checks this method's options (UsageError on a bad value) and returns its settings as JSON,
  // without a device: render validates every method's options before any work.
  std::function<nlohmann::json(const ParsedOptions&)> settings;
  MethodRunner run;
  std::vector<MethodLadder> ladders;
  std::vector<MethodBenchCase> benchCases;
  // Options of other methods it reads as well (mrcs: vpl's --lights, --clamp, ...): no warning when given.
  std::vector<std::string> borrowedOptions = {};
};

// Every method, in the order --help, sweeps and bench suites list them.
const std::vector<const MethodEntry*>& methodRegistry();
const MethodEntry& findMethod(const std::string& name);  // UsageError naming the methods
std::vector<std::string> methodNames();

// --method, --spp, --width, --height, --seed, then every method's own options (no output, no device).
// A function: other files' statics use it.
const std::vector<OptionSpec>& methodOptions();

// Method options written as on the command line ("--method vpl --lights 256"), parsed (bench, sweep).
ParsedOptions parseMethodArgs(const std::string& args);

// Throws UsageError for a bad value of any method option (any method's), and returns a warning for each
// option given that belongs to another method than `method`.
std::vector<std::string> validateMethodOptions(const std::string& method, const ParsedOptions& options);

MethodRun runMethod(const std::string& method, const ParsedOptions& options, VulkanContext& ctx,
                    PipelineLibrary& pipelines, GpuScene& scene, uint32_t width, uint32_t height,
                    const ProgressFn& progress = {});

// The entries, each defined beside its method (render/pt, render/many_light, render/auto).
const MethodEntry& pathTracerMethod();
const MethodEntry& instantRadiosityMethod();
const MethodEntry& rowColumnMethod();
const MethodEntry& sphericalLightsMethod();
const MethodEntry& automaticMethod();  // render/auto: the default

}  // namespace manylight
