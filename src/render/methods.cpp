#include "methods.h"

#include <cmath>
#include <sstream>

namespace manylight {

const std::vector<std::string> kMethods = {"pt", "vpl"};

const std::vector<OptionSpec>& methodOptions() {
  static const std::vector<OptionSpec> options = {
    {"--method", "NAME", "pt", "pt (reference path tracer) or vpl (instant radiosity with clamping)"},
    {"--spp", "N", "", "samples per pixel (default: 64 for pt; primary hits per pixel, 1, for vpl)"},
    {"--width", "W", "512", "image width in pixels"},
    {"--height", "H", "512", "image height in pixels"},
    {"--seed", "S", "1", "seed of the per-pixel random sequences"},
    {"--max-depth", "N", "0", "pt: maximum path segments from the camera; 0 = unlimited (Russian roulette)"},
    {"--lights", "N", "4096", "vpl: number of VPLs to aim for"},
    {"--clamp", "C|off|auto", "auto", "vpl: c of min{c, f_r G}; auto = N / (pi * scene area), see README"},
    {"--vpl-emission", "brdf|diffuse", "brdf", "vpl: VPLs emit through their whole BRDF lobe or its diffuse part"},
    {"--visibility", "shadow-map|hybrid|ray|compare", "shadow-map", "vpl: VPL visibility; hybrid = shadow maps, shadow rays where a map's 2x2 footprint disagrees; compare = shadow maps, measured against rays"},
    {"--shadow-map-size", "S", "32", "vpl: texels per side of each VPL's depth map"},
    {"--direct-samples", "N", "16", "vpl: light samples per primary hit for direct light"},
    {"--compensate", "", "", "vpl: path-trace what clamping removed (Kollig & Keller): an unbiased sum"},
    {"--compensate-spp", "N", "4", "vpl: compensation paths per primary hit"},
  };
  return options;
}

ParsedOptions parseMethodArgs(const std::string& args) {
  std::vector<std::string> words{"manylight", "render"};
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  return parseOptions(methodOptions(), int(argv.size()), argv.data(), 2);
}

PathTracerSettings pathTracerSettings(const ParsedOptions& options) {
  PathTracerSettings settings;
  settings.samplesPerPixel = options.has("--spp") ? options.integer("--spp", 1, 1u << 20) : 64;
  settings.seed = options.integer("--seed", 0, UINT32_MAX);
  settings.maxDepth = options.integer("--max-depth", 0, 1024);
  return settings;
}

InstantRadiositySettings instantRadiositySettings(const ParsedOptions& options) {
  InstantRadiositySettings settings;
  settings.samplesPerPixel = options.has("--spp") ? options.integer("--spp", 1, 1024) : 1;
  settings.seed = options.integer("--seed", 0, UINT32_MAX);
  settings.targetVpls = options.integer("--lights", 1, 1u << 24);
  std::string clamp = options.text("--clamp");
  if (clamp == "off") {
    settings.clampMode = ClampMode::Off;
  } else if (clamp != "auto") {
    settings.clampMode = ClampMode::Fixed;
    settings.clampValue = float(options.number("--clamp", 1e-6, 1e30));
  }
  settings.diffuseEmission = options.choice("--vpl-emission", {"brdf", "diffuse"}) == "diffuse";
  std::string visibility = options.choice("--visibility", {"shadow-map", "hybrid", "ray", "compare"});
  settings.visibility = visibility == "ray"       ? VplVisibility::Ray
                        : visibility == "hybrid"  ? VplVisibility::Hybrid
                        : visibility == "compare" ? VplVisibility::Compare
                                                  : VplVisibility::ShadowMap;
  settings.shadowMapSize = options.integer("--shadow-map-size", 2, 1024);
  settings.directSamples = options.integer("--direct-samples", 1, 4096);
  settings.compensate = options.has("--compensate");
  settings.compensateSpp = options.integer("--compensate-spp", 1, 1024);
  return settings;
}

MethodRun runMethod(const std::string& method, const ParsedOptions& options, VulkanContext& ctx,
                    PipelineLibrary& pipelines, GpuScene& scene, uint32_t width, uint32_t height,
                    const ProgressFn& progress) {
  if (method == "pt") {
    PathTracerSettings s = pathTracerSettings(options);
    return {renderPathTraced(ctx, pipelines, scene, s, width, height, progress),
            {{"method", "pt"}, {"spp", s.samplesPerPixel}, {"seed", s.seed}, {"max_depth", s.maxDepth},
             {"roulette_depth", s.rouletteDepth}}};
  }
  InstantRadiositySettings s = instantRadiositySettings(options);
  float clamp = effectiveClampValue(s, scene.summary);
  return {renderInstantRadiosity(ctx, pipelines, scene, s, width, height, progress),
          {{"method", "vpl"}, {"spp", s.samplesPerPixel}, {"seed", s.seed}, {"lights", s.targetVpls},
           {"clamp", options.text("--clamp")}, {"clamp_value", std::isinf(clamp) ? nlohmann::json("off") : nlohmann::json(clamp)},
           {"vpl_emission", s.diffuseEmission ? "diffuse" : "brdf"}, {"visibility", options.text("--visibility")},
           {"shadow_map_size", s.shadowMapSize}, {"direct_samples", s.directSamples},
           {"compensate", s.compensate}, {"compensate_spp", s.compensateSpp}}};
}

std::vector<std::string> validateMethodOptions(const std::string& method, const ParsedOptions& options) {
  // Every option is checked, whatever the method: a bad value is a mistake even where it does not apply.
  pathTracerSettings(options);
  instantRadiositySettings(options);
  std::vector<std::string> unused;
  const std::string prefix = method == "pt" ? "vpl:" : "pt:";
  for (const OptionSpec& o : methodOptions())
    if (options.has(o.name) && o.help.rfind(prefix, 0) == 0)
      unused.push_back(o.name + " does not apply to --method " + method + "; ignored");
  return unused;
}

}  // namespace manylight
