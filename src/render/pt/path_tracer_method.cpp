// --method pt in the method table: its options, settings, sweep ladder and bench cases.
#include "render/methods.h"
#include "render/pt/path_tracer.h"
#include "render/progressive.h"

namespace manylight {
namespace {

PathTracerSettings pathTracerSettings(const ParsedOptions& options) {
  PathTracerSettings settings;
  settings.samplesPerPixel = options.has("--spp") ? options.integer("--spp", 1, 1u << 20) : 64;
  settings.seed = options.integer("--seed", 0, UINT32_MAX);
  settings.maxDepth = options.integer("--max-depth", 0, 1024);
  if (options.choice("--sampler", {"sobol", "independent"}) == "independent") settings.sobolBounces = 0;
  settings.iterationPixels = iterationPixelSamples(options, settings.samplesPerPixel);
  return settings;
}

nlohmann::json settingsJson(const PathTracerSettings& s) {
  return {{"method", "pt"}, {"spp", s.samplesPerPixel}, {"seed", s.seed}, {"max_depth", s.maxDepth},
          {"roulette_depth", s.rouletteDepth},
          {"sampler", s.sobolBounces > 0 ? "sobol" : "independent"}};
}

std::vector<MethodSetting> sppLadder() {
  std::vector<MethodSetting> ladder;
  for (uint32_t spp = 1; spp <= 4096; spp *= 2)
    ladder.push_back({"pt", std::to_string(spp) + " spp", "--method pt --spp " + std::to_string(spp)});
  return ladder;
}

}  // namespace

const MethodEntry& pathTracerMethod() {
  static const MethodEntry entry{
      "pt",
      "reference path tracer",
      {{"--max-depth", "N", "0", "maximum path segments from the camera; 0 = unlimited (Russian roulette)"},
       {"--sampler", "sobol|independent", "sobol",
        "the first bounces' light points and BRDF directions: Owen-scrambled Sobol' points, or independent"}},
      [](const ParsedOptions& options) { return settingsJson(pathTracerSettings(options)); },
      [](const ParsedOptions& options, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
         uint32_t width, uint32_t height, const ProgressFn& progress) {
        PathTracerSettings s = pathTracerSettings(options);
        return MethodRun{renderPathTraced(ctx, pipelines, scene, s, width, height, progress), settingsJson(s)};
      },
      {{"pt", sppLadder()}},
      {{"tiny", "cornell-pt", "cornell-box.gltf", "--method pt --spp 4 --width 32 --height 32"},
       {"standard", "cornell-pt-64spp", "cornell-box.gltf", "--method pt --spp 64 --width 256 --height 256"},
       {"standard", "corner-pt-64spp", "corner-light.gltf", "--method pt --spp 64 --width 256 --height 256"},
       {"gpu", "cornell-pt-256spp", "cornell-box.gltf", "--method pt --spp 256 --width 1024 --height 1024"}},
  };
  return entry;
}

}  // namespace manylight
