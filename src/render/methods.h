// The rendering methods as the command line names them: their options (one list, shared by render,
// bench and sweep), their settings parsed from those options, and one entry point that runs any of them.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_options.h"
#include "gpu_scene.h"
#include "instant_radiosity.h"
#include "path_tracer.h"

namespace manylight {

extern const std::vector<std::string> kMethods;      // "pt", "vpl"
// --method, --spp, --width, ... (no output, no device). A function: other files' statics use it.
const std::vector<OptionSpec>& methodOptions();

struct MethodRun {
  RenderOutput output;
  nlohmann::json settings;  // the method and every setting it ran with, for stats and EXR headers
};

// Method options written as on the command line ("--method vpl --lights 256"), parsed (bench, sweep).
ParsedOptions parseMethodArgs(const std::string& args);

PathTracerSettings pathTracerSettings(const ParsedOptions& options);
InstantRadiositySettings instantRadiositySettings(const ParsedOptions& options);

// Throws UsageError for a bad value of any method option (any method's), and returns a warning for each
// option given that the method does not use (their help starts with "vpl:" or "pt:").
std::vector<std::string> validateMethodOptions(const std::string& method, const ParsedOptions& options);

MethodRun runMethod(const std::string& method, const ParsedOptions& options, VulkanContext& ctx,
                    PipelineLibrary& pipelines, GpuScene& scene, uint32_t width, uint32_t height,
                    const ProgressFn& progress = {});

}  // namespace manylight
