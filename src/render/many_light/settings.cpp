#include "render/many_light/settings.h"

namespace manylight {

const OptionTable<LightSetSettings>& LightSetSettings::options() {
  static const OptionTable<LightSetSettings> table = {
      integerOption("--lights", &LightSetSettings::count, 1, 1u << 24, "N", "virtual lights to aim for"),
  };
  return table;
}

const OptionTable<LightModelSettings>& LightModelSettings::options() {
  static const OptionTable<LightModelSettings> table = {
      choiceOption(kModelOption, &LightModelSettings::model, {{"vpl", LightModel::Points}, {"vsl", LightModel::Spheres}},
                   "virtual point lights, or virtual spherical lights (Hasan et al. 2009)"),
      choiceOption("--vpl-emission", &LightModelSettings::diffuseEmission, {{"brdf", false}, {"diffuse", true}},
                   "lights emit through their whole BRDF lobe or its diffuse part"),
  };
  return table;
}

const OptionTable<SphericalLightSettings>& SphericalLightSettings::options() {
  static const OptionTable<SphericalLightSettings> table = {
      integerOption("--vsl-k", &SphericalLightSettings::neighbours, 1, 1024, "K", "a light's sphere reaches its K-th nearest light"),
      integerOption("--vsl-samples", &SphericalLightSettings::samples, 1, 64, "S",
                    "directions per sampling strategy (cone, receiver lobe, light lobe) of each sphere's integral"),
  };
  return table;
}

const char* lightSelectionName(LightSelection selection) {
  switch (selection) {
    case LightSelection::All: return "all";
    case LightSelection::RowColumn: return "row-column";
    case LightSelection::Lightcuts: return "lightcuts";
    case LightSelection::StochasticLightcuts: return "stochastic-lightcuts";
  }
  return "?";
}

const OptionTable<LightSelectionSettings>& LightSelectionSettings::options() {
  static const OptionTable<LightSelectionSettings> table = {
      choiceOption(kOption, &LightSelectionSettings::selection,
                   {{lightSelectionName(LightSelection::All), LightSelection::All},
                    {lightSelectionName(LightSelection::RowColumn), LightSelection::RowColumn},
                    {lightSelectionName(LightSelection::Lightcuts), LightSelection::Lightcuts},
                    {lightSelectionName(LightSelection::StochasticLightcuts), LightSelection::StochasticLightcuts}},
                   "every pixel gathers every light, clustered representatives (matrix row-column sampling), each pixel's cut of "
                   "a light tree (lightcuts), or a light drawn in each cluster of such a cut (stochastic lightcuts)"),
  };
  return table;
}

const OptionTable<RowColumnSettings>& RowColumnSettings::options() {
  static const OptionTable<RowColumnSettings> table = {
      integerOption("--rows", &RowColumnSettings::rows, 1, 1u << 16, "R", "pixels whose row of the matrix (every light) is computed"),
      choiceOption("--row-visibility", &RowColumnSettings::rowVisibility,
                   {{"shadow-map", RowVisibility::ShadowMap}, {"ray", RowVisibility::Ray}},
                   "a row sees the lights through a depth map at its point, or a shadow ray to each"),
      integerOption("--row-map-size", &RowColumnSettings::rowMapSize, 2, 1024, "S", "texels per side of a row's depth map"),
      integerOption("--columns", &RowColumnSettings::columns, 1, 1u << 20, "C",
                    "clusters of lights, one representative light rendered for each"),
      choiceOption("--column-selection", &RowColumnSettings::columnSelection,
                   {{"clusters", ColumnSelection::Clusters}, {"uniform", ColumnSelection::Uniform}, {"power", ColumnSelection::Power}},
                   "how the C lights are chosen: clustering of the rows, or (to compare) uniformly or by flux"),
      integerOption("--choice-seed", &RowColumnSettings::choiceSeed, 0, UINT32_MAX, "S",
                    "seed of the projection, the clustering and the representatives"),
      choiceOption("--near-field", &RowColumnSettings::nearField, {{"on", true}, {"off", false}},
                   "the pairs of a light and a receiver close enough to be clamped or nearly: gathered exactly, out of the matrix"),
  };
  return table;
}

const OptionTable<LightcutSettings>& LightcutSettings::options() {
  static const OptionTable<LightcutSettings> table = {
      numberOption("--cut-error", &LightcutSettings::cutError, 0, 1, "E",
                   "a pixel's clusters are refined until each one's error bound is at most E times the pixel's estimate"),
      integerOption("--max-cut", &LightcutSettings::maxCut, 1, 4096, "N", "clusters of a pixel's cut at most"),
  };
  return table;
}

const OptionTable<StochasticLightcutSettings>& StochasticLightcutSettings::options() {
  static const OptionTable<StochasticLightcutSettings> table = {
      integerOption("--cut-size", &StochasticLightcutSettings::cutSize, 1, 1024, "N",
                    "clusters of a pixel's stochastic cut, one light drawn in each"),
  };
  return table;
}

const OptionTable<LightTreeSettings>& LightTreeSettings::options() {
  static const OptionTable<LightTreeSettings> table = {
      integerOption("--cut-seed", &LightTreeSettings::choiceSeed, 0, UINT32_MAX, "S",
                    "seed of the light tree's representatives and of stochastic lightcuts' draws"),
  };
  return table;
}

const OptionTable<VisibilitySettings>& VisibilitySettings::options() {
  static const OptionTable<VisibilitySettings> table = {
      choiceOption(kOption, &VisibilitySettings::mode,
                   {{"shadow-map", VplVisibility::ShadowMap}, {"hybrid", VplVisibility::Hybrid},
                    {"ray", VplVisibility::Ray}, {"compare", VplVisibility::Compare}},
                   "how a receiver sees a light; hybrid = shadow maps, shadow rays where a map's 2x2 footprint "
                   "disagrees; compare = shadow maps, measured against rays (default: ray, the only one that lets no light "
                   "through a closed wall)"),
  };
  return table;
}

const OptionTable<ShadowMapSettings>& ShadowMapSettings::options() {
  static const OptionTable<ShadowMapSettings> table = {
      integerOption("--shadow-map-size", &ShadowMapSettings::size, 2, 1024, "S", "texels per side of each light's depth map"),
  };
  return table;
}

namespace {

Option<ClampSettings> clampOption() {
  Option<ClampSettings> o{ClampSettings::kOption, "C|off|auto|progressive",
                          "c of min{c, f_r G}; auto = N / (pi * scene area); progressive: auto for all the "
                          "iterations' lights so far (default: auto for point lights, off for spherical lights)",
                          ClampSettings::kGroup};
  o.parse = [](ClampSettings& s, const std::string& text) {
    if (text == "off") s.clamp = Clamp{ClampMode::Off};
    else if (text == "auto") s.clamp = Clamp{ClampMode::Auto};
    else if (text == "progressive") s.clamp = Clamp{ClampMode::Progressive};
    else s.clamp = Clamp{ClampMode::Fixed, float(option_detail::parseNumber(ClampSettings::kOption, text, 1e-6, 1e30))};
  };
  o.format = [](const ClampSettings& s) -> std::optional<std::string> {
    if (!s.clamp) return std::nullopt;
    switch (s.clamp->mode) {
      case ClampMode::Off: return "off";
      case ClampMode::Auto: return "auto";
      case ClampMode::Progressive: return "progressive";
      case ClampMode::Fixed: return option_detail::formatNumber(s.clamp->value);
    }
    return std::nullopt;
  };
  o.json = [format = o.format](const ClampSettings& s) {
    if (s.clamp && s.clamp->mode == ClampMode::Fixed) return nlohmann::json(s.clamp->value);
    const std::optional<std::string> text = format(s);
    return text ? nlohmann::json(*text) : nlohmann::json(nullptr);
  };
  return o;
}

}  // namespace

const OptionTable<ClampSettings>& ClampSettings::options() {
  static const OptionTable<ClampSettings> table = {clampOption()};
  return table;
}

const OptionTable<CompensationSettings>& CompensationSettings::options() {
  static const OptionTable<CompensationSettings> table = {
      flagOption("--compensate", &CompensationSettings::enabled,
                 "path-trace what clamping removed (Kollig & Keller): an unbiased sum (point lights)"),
      integerOption("--compensate-spp", &CompensationSettings::pathsPerHit, 1, 1024, "N", "compensation paths per primary hit"),
  };
  return table;
}

const OptionTable<CausticsSettings>& CausticsSettings::options() {
  static const OptionTable<CausticsSettings> table = {
      choiceOption(CausticsSettings::kOption, &CausticsSettings::mode, {{"light", CausticMode::LightTraced}, {"vpls", CausticMode::Vpls}},
                   "caustics (light -> near-mirror or glass -> seen surface): light-traced, or by the VPLs (and "
                   "compensation) as the rest, which cannot see through glass"),
  };
  return table;
}

const OptionTable<NearMirrorSettings>& NearMirrorSettings::options() {
  static const OptionTable<NearMirrorSettings> table = {
      choiceOption(NearMirrorSettings::kOption, &NearMirrorSettings::through, {{"through", true}, {"gather", false}},
                   "a pixel on a near mirror gathers where its reflection lands, or on the mirror (its few "
                   "lights, clamped); glass is always seen through"),
  };
  return table;
}

const OptionTable<DirectLightSettings>& DirectLightSettings::options() {
  static const OptionTable<DirectLightSettings> table = {
      integerOption("--direct-samples", &DirectLightSettings::samples, 1, 4096, "N", "light samples per primary hit for direct light"),
      integerOption("--direct-spp", &DirectLightSettings::pixelSamples, 1, 65536, "K",
                    "pixel samples of the direct light, at least --spp: the first --spp gather the lights too "
                    "(default: --spp)"),
  };
  return table;
}

const OptionTable<ManyLightSettings>& ManyLightSettings::options() {
  static const OptionTable<ManyLightSettings> table = [] {
    OptionTable<ManyLightSettings> all;
    append(all, lift(&ManyLightSettings::lights, LightSetSettings::options()));
    append(all, lift(&ManyLightSettings::model, LightModelSettings::options()));
    append(all, lift(&ManyLightSettings::spheres, SphericalLightSettings::options()));
    append(all, lift(&ManyLightSettings::clamp, ClampSettings::options()));
    append(all, lift(&ManyLightSettings::compensation, CompensationSettings::options()));
    append(all, lift(&ManyLightSettings::visibility, VisibilitySettings::options()));
    append(all, lift(&ManyLightSettings::shadowMaps, ShadowMapSettings::options()));
    append(all, lift(&ManyLightSettings::direct, DirectLightSettings::options()));
    append(all, lift(&ManyLightSettings::caustics, CausticsSettings::options()));
    append(all, lift(&ManyLightSettings::nearMirrors, NearMirrorSettings::options()));
    append(all, lift(&ManyLightSettings::selection, LightSelectionSettings::options()));
    append(all, lift(&ManyLightSettings::rowColumn, RowColumnSettings::options()));
    append(all, lift(&ManyLightSettings::lightcuts, LightcutSettings::options()));
    append(all, lift(&ManyLightSettings::stochasticCuts, StochasticLightcutSettings::options()));
    append(all, lift(&ManyLightSettings::lightTree, LightTreeSettings::options()));
    return all;
  }();
  return table;
}

}  // namespace manylight
