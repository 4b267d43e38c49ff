// --method mrcs in the method table: matrix row-column sampling over instant radiosity's VPLs; its
// options (and those of vpl it reads), settings, sweep ladder and bench cases.
#include <cmath>

#include "render/methods.h"
#include "render/many_light/row_column.h"
#include "render/many_light/spherical_lights.h"

namespace manylight {
namespace {

RowColumnSettings rowColumnSettings(const ParsedOptions& options) {
  RowColumnSettings settings;
  settings.lights = instantRadiositySettings(options);
  if (options.choice("--light-model", {"vpl", "vsl"}) == "vsl") {
    if (settings.lights.compensate)
      throw UsageError("--compensate: compensates point lights' clamping, not --light-model vsl");
    applySphericalLightOptions(options, settings.lights);
  }
  settings.rows = options.integer("--rows", 1, 1u << 16);
  settings.rowVisibility =
      options.choice("--row-visibility", {"shadow-map", "ray"}) == "ray" ? RowVisibility::Ray : RowVisibility::ShadowMap;
  settings.rowMapSize = options.integer("--row-map-size", 2, 1024);
  settings.columns = options.integer("--columns", 1, 1u << 20);
  std::string selection = options.choice("--column-selection", {"clusters", "uniform", "power"});
  settings.selection = selection == "uniform" ? ColumnSelection::Uniform
                       : selection == "power" ? ColumnSelection::Power
                                              : ColumnSelection::Clusters;
  settings.choiceSeed = options.integer("--choice-seed", 0, UINT32_MAX);
  settings.nearField = options.choice("--near-field", {"on", "off"}) == "on";
  if (options.has("--spp") && settings.lights.samplesPerPixel != 1)
    throw UsageError("--spp: --method mrcs renders one primary hit per pixel");
  return settings;
}

nlohmann::json settingsJson(const RowColumnSettings& s, const ParsedOptions& options, const nlohmann::json& clampValue) {
  return {{"method", "mrcs"}, {"seed", s.lights.seed}, {"lights", s.lights.targetVpls}, {"rows", s.rows},
          {"row_visibility", options.text("--row-visibility")}, {"row_map_size", s.rowMapSize},
          {"columns", s.columns}, {"column_selection", options.text("--column-selection")},
          {"choice_seed", s.choiceSeed}, {"near_field", s.nearField}, {"clamp", s.lights.clampMode == ClampMode::Off ? "off" : options.text("--clamp")},
          {"clamp_value", clampValue},
          {"vpl_emission", s.lights.diffuseEmission ? "diffuse" : "brdf"},
          {"visibility", options.text("--visibility")}, {"shadow_map_size", s.lights.shadowMapSize},
          {"direct_samples", s.lights.directSamples}, {"compensate", s.lights.compensate},
          {"compensate_spp", s.lights.compensateSpp}, {"caustics", options.text("--caustics")},
          {"near_mirrors", options.text("--near-mirrors")},
          {"light_model", s.lights.sphericalLights ? "vsl" : "vpl"},
          {"vsl_k", s.lights.vslNeighbours}, {"vsl_samples", s.lights.vslSamples}};
}

MethodRun run(const ParsedOptions& options, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
              uint32_t width, uint32_t height, const ProgressFn& progress) {
  RowColumnSettings s = rowColumnSettings(options);
  float clamp = effectiveClampValue(s.lights, scene.summary);
  return {renderRowColumn(ctx, pipelines, scene, s, width, height, progress),
          settingsJson(s, options, clampJson(clamp))};
}

std::vector<MethodSetting> columnLadder() {  // 16k VPLs, 256 rows, more columns
  std::vector<MethodSetting> ladder;
  for (uint32_t columns : {64u, 256u, 1024u, 4096u})
    ladder.push_back({"mrcs 16k VPLs", std::to_string(columns) + " columns",
                      "--method mrcs --lights 16384 --rows 256 --columns " + std::to_string(columns)});
  return ladder;
}

}  // namespace

const MethodEntry& rowColumnMethod() {
  static const MethodEntry entry{
      "mrcs",
      "matrix row-column sampling over VPLs (Hasan et al. 2007)",
      {{"--rows", "R", "256", "pixels whose row of the matrix (every light) is computed"},
       {"--row-visibility", "shadow-map|ray", "shadow-map",
        "a row sees the lights through a depth map at its point, or a shadow ray to each"},
       {"--row-map-size", "S", "32", "texels per side of a row's depth map"},
       {"--columns", "C", "1024", "clusters of lights, one representative light rendered for each"},
       {"--column-selection", "clusters|uniform|power", "clusters",
        "how the C lights are chosen: clustering of the rows, or (to compare) uniformly or by flux"},
       {"--choice-seed", "S", "1", "seed of the projection, the clustering and the representatives"},
       {"--near-field", "on|off", "on",
        "the pairs of a light and a receiver close enough to be clamped or nearly: gathered exactly, out of the matrix"},
       {"--light-model", "vpl|vsl", "vpl", "cluster point lights, or virtual spherical lights (vsl's --vsl-k, --vsl-samples)"}},
      [](const ParsedOptions& options) { return settingsJson(rowColumnSettings(options), options, nullptr); },
      run,
      {{"mrcs", columnLadder()}},
      {{"tiny", "cornell-mrcs", "cornell-box.gltf",
        "--method mrcs --lights 1024 --rows 64 --columns 128 --shadow-map-size 16 --width 32 --height 32"},
       {"standard", "cornell-mrcs-16k", "cornell-box.gltf",
        "--method mrcs --lights 16384 --rows 256 --columns 1024 --width 256 --height 256"}},
      {"--lights", "--clamp", "--vpl-emission", "--visibility", "--shadow-map-size", "--direct-samples",
       "--compensate", "--compensate-spp", "--caustics", "--near-mirrors", "--vsl-k", "--vsl-samples"},
  };
  return entry;
}

}  // namespace manylight
