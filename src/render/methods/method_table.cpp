#include "render/methods/method_table.h"

namespace manylight {
namespace {

constexpr uint32_t kLadderLights[] = {256u, 1024u, 4096u, 16384u, 65536u};

std::vector<LadderRung> sppLadder() {
  std::vector<LadderRung> ladder;
  for (uint32_t spp = 1; spp <= 4096; spp *= 2) {
    RenderSettings s = presetSettings(Method::PathTracer);
    s.frame.samplesPerPixel = spp;
    ladder.push_back({"pt", std::to_string(spp) + " spp", s});
  }
  return ladder;
}

// Instant radiosity, clamped automatically and not at all: the clamp's bias against its noise.
std::vector<LadderRung> clampLadder() {
  std::vector<LadderRung> ladder;
  for (ClampMode mode : {ClampMode::Auto, ClampMode::Off})
    for (uint32_t lights : kLadderLights) {
      RenderSettings s = presetSettings(Method::Vpl);
      s.manyLight.lights.count = lights;
      s.manyLight.clamp.clamp = Clamp{mode};
      ladder.push_back({std::string("vpl clamp=") + (mode == ClampMode::Auto ? "auto" : "off"),
                        std::to_string(lights) + " VPLs", s});
    }
  return ladder;
}

std::vector<LadderRung> compensatedLadder() {  // automatic clamp plus compensation: unbiased
  std::vector<LadderRung> ladder;
  for (uint32_t lights : kLadderLights) {
    RenderSettings s = presetSettings(Method::Vpl);
    s.manyLight.lights.count = lights;
    s.manyLight.compensation.enabled = true;
    ladder.push_back({"vpl compensated", std::to_string(lights) + " VPLs", s});
  }
  return ladder;
}

std::vector<LadderRung> sphereLadder() {  // the blur converges as the light count grows
  std::vector<LadderRung> ladder;
  for (uint32_t lights : kLadderLights) {
    RenderSettings s = presetSettings(Method::Vsl);
    s.manyLight.lights.count = lights;
    ladder.push_back({"vsl", std::to_string(lights) + " VSLs", s});
  }
  return ladder;
}

std::vector<LadderRung> columnLadder() {  // 16k VPLs, 256 rows, more columns
  std::vector<LadderRung> ladder;
  for (uint32_t columns : {64u, 256u, 1024u, 4096u}) {
    RenderSettings s = presetSettings(Method::RowColumn);
    s.manyLight.lights.count = 16384;
    s.manyLight.rowColumn.rows = 256;
    s.manyLight.rowColumn.columns = columns;
    ladder.push_back({"mrcs 16k VPLs", std::to_string(columns) + " columns", s});
  }
  return ladder;
}

// 16k VPLs, the cut's error bound from loose to tight (the paper's 2 % among them).
std::vector<LadderRung> cutLadder() {
  std::vector<LadderRung> ladder;
  for (float error : {0.2f, 0.1f, 0.05f, 0.02f, 0.01f}) {
    RenderSettings s = presetSettings(Method::Lightcuts);
    s.manyLight.lights.count = 16384;
    s.manyLight.lightcuts.cutError = error;
    ladder.push_back({"lightcuts 16k VPLs", "cut error " + option_detail::formatNumber(error), s});
  }
  return ladder;
}

// 16k VPLs, larger stochastic cuts: the noise falls as the cut grows.
std::vector<LadderRung> stochasticCutLadder() {
  std::vector<LadderRung> ladder;
  for (uint32_t size : {4u, 16u, 64u, 256u}) {
    RenderSettings s = presetSettings(Method::StochasticLightcuts);
    s.manyLight.lights.count = 16384;
    s.manyLight.stochasticCuts.cutSize = size;
    ladder.push_back({"stochastic lightcuts 16k VPLs", std::to_string(size) + " clusters", s});
  }
  return ladder;
}

}  // namespace

const std::vector<MethodLadder>& methodLadders() {
  static const std::vector<MethodLadder> ladders = {
      {"pt", sppLadder()},         {"vpl", clampLadder()}, {"vpl-compensated", compensatedLadder()},
      {"vsl", sphereLadder()},     {"mrcs", columnLadder()}, {"lightcuts", cutLadder()},
      {"stochastic-lightcuts", stochasticCutLadder()},
  };
  return ladders;
}

const std::vector<MethodBenchCase>& methodBenchCases() {
  static const std::vector<MethodBenchCase> cases = {
      {"tiny", "cornell-auto", "cornell-box.gltf", "--method auto --lights 256 --pilot-lights 256 --width 32 --height 32"},
      {"tiny", "cornell-pt", "cornell-box.gltf", "--method pt --spp 4 --width 32 --height 32"},
      {"tiny", "cornell-vpl", "cornell-box.gltf", "--method vpl --lights 256 --visibility shadow-map --shadow-map-size 16 --width 32 --height 32"},
      {"tiny", "corner-vsl", "corner-light.gltf", "--method vsl --lights 256 --visibility shadow-map --shadow-map-size 16 --width 32 --height 32"},
      {"tiny", "cornell-mrcs", "cornell-box.gltf",
       "--method mrcs --lights 1024 --rows 64 --columns 128 --visibility shadow-map --shadow-map-size 16 --width 32 --height 32"},
      {"tiny", "cornell-lightcuts", "cornell-box.gltf", "--method lightcuts --lights 1024 --width 32 --height 32"},
      {"tiny", "cornell-stochastic-lightcuts", "cornell-box.gltf",
       "--method stochastic-lightcuts --lights 1024 --cut-size 32 --width 32 --height 32"},
      {"standard", "kitchen-auto-4k", "kitchen.gltf", "--method auto --lights 4096 --width 256 --height 256"},
      {"standard", "cornell-pt-64spp", "cornell-box.gltf", "--method pt --spp 64 --width 256 --height 256"},
      {"standard", "corner-pt-64spp", "corner-light.gltf", "--method pt --spp 64 --width 256 --height 256"},
      {"standard", "cornell-vpl-4k", "cornell-box.gltf", "--method vpl --lights 4096 --width 256 --height 256"},
      // The same render with every feature compiled in: what specialising to a diffuse scene saves.
      {"standard", "cornell-vpl-4k-general", "cornell-box.gltf",
       "--method vpl --lights 4096 --width 256 --height 256 --shader-variants general"},
      {"standard", "corner-vpl-4k", "corner-light.gltf", "--method vpl --lights 4096 --width 256 --height 256"},
      {"standard", "corner-vpl-4k-diffuse", "corner-light.gltf",
       "--method vpl --lights 4096 --vpl-emission diffuse --width 256 --height 256"},
      {"standard", "corner-vsl-4k", "corner-light.gltf", "--method vsl --lights 4096 --width 256 --height 256"},
      {"standard", "cornell-mrcs-16k", "cornell-box.gltf",
       "--method mrcs --lights 16384 --rows 256 --columns 1024 --width 256 --height 256"},
      {"gpu", "cornell-pt-256spp", "cornell-box.gltf", "--method pt --spp 256 --width 1024 --height 1024"},
      {"gpu", "cornell-vpl-64k", "cornell-box.gltf", "--method vpl --lights 65536 --visibility shadow-map --shadow-map-size 64 --width 1024 --height 1024"},
      {"gpu", "cornell-vpl-64k-general", "cornell-box.gltf",
       "--method vpl --lights 65536 --visibility shadow-map --shadow-map-size 64 --width 1024 --height 1024 --shader-variants general"},
      {"gpu", "corner-vpl-64k", "corner-light.gltf", "--method vpl --lights 65536 --visibility shadow-map --shadow-map-size 64 --width 1024 --height 1024"},
      {"gpu", "corner-vsl-64k", "corner-light.gltf", "--method vsl --lights 65536 --visibility shadow-map --shadow-map-size 64 --width 1024 --height 1024"},
  };
  return cases;
}

}  // namespace manylight
