// --method vpl in the method table: instant radiosity with clamping and compensation; its options,
// settings, sweep ladders and bench cases.
#include <cmath>

#include "render/many_light/instant_radiosity_entry.h"
#include "render/progressive.h"

namespace manylight {

InstantRadiositySettings instantRadiositySettings(const ParsedOptions& options) {
  InstantRadiositySettings settings;
  settings.samplesPerPixel = options.has("--spp") ? options.integer("--spp", 1, 1024) : 1;
  settings.seed = options.integer("--seed", 0, UINT32_MAX);
  if (options.has("--direct-spp")) {
    const uint32_t directSpp = options.integer("--direct-spp", 1, 65536);
    if (directSpp < settings.samplesPerPixel)
      throw UsageError("--direct-spp " + std::to_string(directSpp) + " is below --spp " +
                       std::to_string(settings.samplesPerPixel) + ": every gathering sample is a direct-light sample too");
    settings.directOnlyPixelSamples = directSpp - settings.samplesPerPixel;
  }
  // An iteration's pixel samples are its direct-light samples (the gathering ones are their first).
  settings.iterationPixels = iterationPixelSamples(options, settings.directPixelSamples());
  settings.targetVpls = options.integer("--lights", 1, 1u << 24);
  std::string clamp = options.text("--clamp");
  if (clamp == "off") {
    settings.clampMode = ClampMode::Off;
  } else if (clamp == "progressive") {
    // Iteration I of a progressive render clamps as a render of (I + 1) times its lights would: the
    // automatic c grows with the lights traced so far, so the mean of the iterations converges (README).
    settings.clampLightMultiple = options.integer("--iteration-index", 0, UINT32_MAX - 1) + 1;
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
  settings.caustics = options.choice("--caustics", {"light", "vpls"}) == "vpls" ? CausticMode::Vpls
                                                                               : CausticMode::LightTraced;
  settings.throughNearMirrors = options.choice("--near-mirrors", {"through", "gather"}) == "through";
  return settings;
}

nlohmann::json instantRadiositySettingsJson(const InstantRadiositySettings& s, const ParsedOptions& options,
                                            const nlohmann::json& clampValue) {
  nlohmann::json json = {
      {"method", s.sphericalLights ? "vsl" : "vpl"}, {"spp", s.samplesPerPixel}, {"seed", s.seed},
      {"lights", s.targetVpls}, {"clamp", s.clampMode == ClampMode::Off ? "off" : options.text("--clamp")},
      {"clamp_value", clampValue}, {"vpl_emission", s.diffuseEmission ? "diffuse" : "brdf"},
      {"visibility", options.text("--visibility")}, {"shadow_map_size", s.shadowMapSize},
      {"direct_samples", s.directSamples}, {"direct_spp", s.directPixelSamples()}};
  if (s.sphericalLights) {
    json["vsl_k"] = s.vslNeighbours;
    json["vsl_samples"] = s.vslSamples;
  } else {
    json["compensate"] = s.compensate;
    json["compensate_spp"] = s.compensateSpp;
  }
  json["caustics"] = options.text("--caustics");
  json["near_mirrors"] = options.text("--near-mirrors");
  return json;
}

MethodRun runInstantRadiosity(const InstantRadiositySettings& s, const ParsedOptions& options, VulkanContext& ctx,
                              PipelineLibrary& pipelines, GpuScene& scene, uint32_t width, uint32_t height,
                              const ProgressFn& progress) {
  return {renderInstantRadiosity(ctx, pipelines, scene, s, width, height, progress),
          instantRadiositySettingsJson(s, options, clampJson(effectiveClampValue(s, scene.summary)))};
}

std::function<nlohmann::json(const ParsedOptions&)> instantRadiositySettingsJsonFn(InstantRadiositySettingsFn toSettings) {
  return [toSettings](const ParsedOptions& options) {
    return instantRadiositySettingsJson(toSettings(options), options, nullptr);
  };
}

MethodRunner instantRadiosityRunner(InstantRadiositySettingsFn toSettings) {
  return [toSettings](const ParsedOptions& options, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                      uint32_t width, uint32_t height, const ProgressFn& progress) {
    return runInstantRadiosity(toSettings(options), options, ctx, pipelines, scene, width, height, progress);
  };
}

namespace {

constexpr uint32_t kLadderVpls[] = {256u, 1024u, 4096u, 16384u, 65536u};

std::vector<MethodSetting> clampLadder() {
  std::vector<MethodSetting> ladder;
  for (const char* clamp : {"auto", "off"})
    for (uint32_t vpls : kLadderVpls)
      ladder.push_back({std::string("vpl clamp=") + clamp, std::to_string(vpls) + " VPLs",
                        "--method vpl --lights " + std::to_string(vpls) + " --clamp " + clamp});
  return ladder;
}

std::vector<MethodSetting> compensatedLadder() {  // automatic clamp plus compensation: unbiased
  std::vector<MethodSetting> ladder;
  for (uint32_t vpls : kLadderVpls)
    ladder.push_back({"vpl compensated", std::to_string(vpls) + " VPLs",
                      "--method vpl --lights " + std::to_string(vpls) + " --compensate"});
  return ladder;
}

}  // namespace

const MethodEntry& instantRadiosityMethod() {
  static const MethodEntry entry{
      "vpl",
      "instant radiosity with clamping",
      {{"--lights", "N", "4096", "number of VPLs to aim for"},
       {"--clamp", "C|off|auto|progressive", "auto",
        "c of min{c, f_r G}; auto = N / (pi * scene area); progressive: auto for all the iterations' lights so far (README)"},
       {"--vpl-emission", "brdf|diffuse", "brdf", "VPLs emit through their whole BRDF lobe or its diffuse part"},
       {"--visibility", "shadow-map|hybrid|ray|compare", "shadow-map",
        "VPL visibility; hybrid = shadow maps, shadow rays where a map's 2x2 footprint disagrees; compare = "
        "shadow maps, measured against rays"},
       {"--shadow-map-size", "S", "32", "texels per side of each VPL's depth map"},
       {"--direct-samples", "N", "16", "light samples per primary hit for direct light"},
       {"--direct-spp", "K", "--spp", "pixel samples of the direct light: the first --spp gather the lights too"},
       {"--compensate", "", "", "path-trace what clamping removed (Kollig & Keller): an unbiased sum"},
       {"--compensate-spp", "N", "4", "compensation paths per primary hit"},
       {"--caustics", "light|vpls", "light",
        "caustics (light -> near-mirror -> seen surface): light-traced, or by the VPLs (and compensation) as the rest"},
       {"--near-mirrors", "through|gather", "through",
        "a pixel on a near mirror gathers where its reflection lands, or on the mirror (its few lights, clamped)"}},
      instantRadiositySettingsJsonFn(instantRadiositySettings),
      instantRadiosityRunner(instantRadiositySettings),
      {{"vpl", clampLadder()}, {"vpl-compensated", compensatedLadder()}},
      {{"tiny", "cornell-vpl", "cornell-box.gltf", "--method vpl --lights 256 --shadow-map-size 16 --width 32 --height 32"},
       {"standard", "cornell-vpl-4k", "cornell-box.gltf", "--method vpl --lights 4096 --width 256 --height 256"},
       // The same render with every feature compiled in: what specialising to a diffuse scene saves.
       {"standard", "cornell-vpl-4k-general", "cornell-box.gltf",
        "--method vpl --lights 4096 --width 256 --height 256 --shader-variants general"},
       {"standard", "corner-vpl-4k", "corner-light.gltf", "--method vpl --lights 4096 --width 256 --height 256"},
       {"standard", "corner-vpl-4k-diffuse", "corner-light.gltf",
        "--method vpl --lights 4096 --vpl-emission diffuse --width 256 --height 256"},
       {"gpu", "cornell-vpl-64k", "cornell-box.gltf",
        "--method vpl --lights 65536 --shadow-map-size 64 --width 1024 --height 1024"},
       {"gpu", "cornell-vpl-64k-general", "cornell-box.gltf",
        "--method vpl --lights 65536 --shadow-map-size 64 --width 1024 --height 1024 --shader-variants general"},
       {"gpu", "corner-vpl-64k", "corner-light.gltf",
        "--method vpl --lights 65536 --shadow-map-size 64 --width 1024 --height 1024"}},
  };
  return entry;
}

}  // namespace manylight
