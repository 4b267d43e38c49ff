// --method vsl in the method table: instant radiosity's stages with virtual spherical lights; its
// options (and those of vpl it reads), settings, sweep ladder and bench cases.
#include "render/many_light/instant_radiosity_entry.h"
#include "render/many_light/spherical_lights.h"

namespace manylight {

void applySphericalLightOptions(const ParsedOptions& options, InstantRadiositySettings& settings) {
  settings.sphericalLights = true;
  settings.vslNeighbours = options.integer("--vsl-k", 1, 1024);
  settings.vslSamples = options.integer("--vsl-samples", 1, 64);
  if (!options.has("--clamp")) settings.clampMode = ClampMode::Off;
  // Compensation paths add back the residual of a point light's clamped f_r G; a sphere's clamp bounds a
  // different quantity (its cone integral), whose residual no compensation path estimates. --method vsl
  // does not take --compensate (the option check warns that it is vpl's); mrcs refuses the pair.
  settings.compensate = false;
}

namespace {

InstantRadiositySettings sphericalLightSettings(const ParsedOptions& options) {
  InstantRadiositySettings settings = instantRadiositySettings(options);
  applySphericalLightOptions(options, settings);
  return settings;
}

std::vector<MethodSetting> lightLadder() {  // the blur converges as the light count grows
  std::vector<MethodSetting> ladder;
  for (uint32_t lights : {256u, 1024u, 4096u, 16384u, 65536u})
    ladder.push_back({"vsl", std::to_string(lights) + " VSLs", "--method vsl --lights " + std::to_string(lights)});
  return ladder;
}

}  // namespace

const MethodEntry& sphericalLightsMethod() {
  static const MethodEntry entry{
      "vsl",
      "instant radiosity with virtual spherical lights (Hasan et al. 2009)",
      {{"--vsl-k", "K", "10", "a light's sphere reaches its K-th nearest light"},
       {"--vsl-samples", "S", "1", "directions per sampling strategy (cone, receiver lobe, light lobe) of each VSL integral"}},
      instantRadiositySettingsJsonFn(sphericalLightSettings),
      instantRadiosityRunner(sphericalLightSettings),
      {{"vsl", lightLadder()}},
      {{"tiny", "corner-vsl", "corner-light.gltf", "--method vsl --lights 256 --shadow-map-size 16 --width 32 --height 32"},
       {"standard", "corner-vsl-4k", "corner-light.gltf", "--method vsl --lights 4096 --width 256 --height 256"},
       {"gpu", "corner-vsl-64k", "corner-light.gltf",
        "--method vsl --lights 65536 --shadow-map-size 64 --width 1024 --height 1024"}},
      {"--lights", "--clamp", "--vpl-emission", "--visibility", "--shadow-map-size", "--direct-samples", "--direct-spp"},
  };
  return entry;
}

}  // namespace manylight
