// The many-light pipeline's settings, one group per concern, each declaring its options beside its fields
// (settings.cpp: name, range or choices, help; the default is the initialiser here). The presets vpl, vsl
// and mrcs are values of these (presets.h); the pipeline reads the groups its stages need (pipeline.h),
// and only those apply.
#pragma once
#include <cstdint>
#include <optional>
#include <tuple>

#include "render/options.h"

namespace manylight {

struct LightSetSettings {
  static constexpr const char* kGroup = "light set";
  uint32_t count = 4096;  // light paths are traced until at least this many virtual lights exist
  static const OptionTable<LightSetSettings>& options();
};

enum class LightModel { Points, Spheres };

struct LightModelSettings {
  static constexpr const char* kGroup = "light model";
  static constexpr const char* kModelOption = "--light-model";  // the automatic plan follows it where given
  LightModel model = LightModel::Points;
  bool diffuseEmission = false;  // lights emit through the Lambertian part of their BRDF only
  static const OptionTable<LightModelSettings>& options();
};

// Virtual spherical lights (Hasan, Krivanek, Walter & Bala 2009): each light's sphere reaches its k-th
// nearest light, so spheres overlap their neighbours and shrink as the light count grows.
struct SphericalLightSettings {
  static constexpr const char* kGroup = "spherical lights";
  // The paper's choice; docs/methods/vsl.md says what other values measured.
  uint32_t neighbours = 10;
  uint32_t samples = 1;  // directions per sampling strategy of each sphere's cone integral (vsl.glsl)
  static const OptionTable<SphericalLightSettings>& options();
};

enum class LightSelection { All, RowColumn, Lightcuts, StochasticLightcuts };

// "all", "row-column", "lightcuts", "stochastic-lightcuts"
const char* lightSelectionName(LightSelection selection);

struct LightSelectionSettings {
  static constexpr const char* kGroup = "light selection";
  static constexpr const char* kOption = "--light-selection";  // the automatic plan follows it where given
  LightSelection selection = LightSelection::All;
  static const OptionTable<LightSelectionSettings>& options();
};

// How row-column sampling's rows see the lights: a shadow ray per (row, light), or the paper's way, one
// depth map at each row point looked up toward every light.
enum class RowVisibility { Ray, ShadowMap };
// How its C rendered columns are chosen: by the clustering (the method), or, for comparison, C lights
// drawn uniformly (weight L / C) or in proportion to their flux (weight 1 / (C p)), with replacement.
enum class ColumnSelection { Clusters, Uniform, Power };

// Matrix row-column sampling (Hasan, Pellacini & Bala 2007): row_column.h.
struct RowColumnSettings {
  static constexpr const char* kGroup = "row-column sampling";
  uint32_t rows = 256;  // R
  RowVisibility rowVisibility = RowVisibility::ShadowMap;
  uint32_t rowMapSize = 32;  // texels per side of a row's map
  uint32_t columns = 1024;   // C
  ColumnSelection columnSelection = ColumnSelection::Clusters;
  uint32_t choiceSeed = 1;  // the projection's, the clustering's and the representatives' random choices
  bool nearField = true;    // the near pairs gathered exactly, out of the matrix (near_field.h)
  static const OptionTable<RowColumnSettings>& options();
};

// Lightcuts (Walter et al. 2005): light_cuts.h.
struct LightcutSettings {
  static constexpr const char* kGroup = "lightcuts";
  // The paper's: a cluster whose error bound is within 2 % of the pixel's estimate is not refined
  // (Weber's law: below what the eye tells apart).
  float cutError = 0.02f;
  uint32_t maxCut = 1000;  // the paper's largest cut
  static const OptionTable<LightcutSettings>& options();
};

// Stochastic lightcuts (Yuksel 2019): light_cuts.h.
struct StochasticLightcutSettings {
  static constexpr const char* kGroup = "stochastic lightcuts";
  uint32_t cutSize = 64;  // clusters a pixel, one light drawn in each (the paper's figures use 16-1024)
  static const OptionTable<StochasticLightcutSettings>& options();
};

// The light tree both lightcuts build (light_tree.h).
struct LightTreeSettings {
  static constexpr const char* kGroup = "light tree";
  uint32_t choiceSeed = 1;  // the clusters' representatives, and stochastic lightcuts' draws
  static const OptionTable<LightTreeSettings>& options();
};

// ShadowMap: depth maps only; Hybrid: depth maps, with an exact shadow ray for each pair whose 2x2 map
// footprint disagrees (edges, where maps leak); Ray: shadow rays only; Compare: maps for the image, rays
// to measure how they differ.
enum class VplVisibility { ShadowMap, Hybrid, Ray, Compare };
inline bool usesShadowMaps(VplVisibility v) { return v != VplVisibility::Ray; }

struct VisibilitySettings {
  static constexpr const char* kGroup = "visibility";
  static constexpr const char* kOption = "--visibility";  // the automatic plan follows it where given
  // Shadow rays by default: shadow maps let light through closed walls (a room lit from outside, or
  // through a window), which no setting of theirs rules out; the automatic plan chooses maps where its
  // pilot measures that they agree with rays.
  VplVisibility mode = VplVisibility::Ray;
  static const OptionTable<VisibilitySettings>& options();
};

struct ShadowMapSettings {
  static constexpr const char* kGroup = "shadow maps";
  uint32_t size = 32;  // texels per side of each light's hemi-octahedral depth map
  static const OptionTable<ShadowMapSettings>& options();
};

// Auto: c = N / (pi A) for N lights over the scene's area A (pipeline.h); Progressive: iteration I of a
// progressive render clamps as a render of (I + 1) times its lights would, so the iterations' mean
// converges; Fixed: the value given; Off: no clamping.
enum class ClampMode { Auto, Progressive, Fixed, Off };
struct Clamp {
  ClampMode mode = ClampMode::Auto;
  float value = 0;  // Fixed: c of min{c, f_r G}
  bool operator==(const Clamp&) const = default;
};

struct ClampSettings {
  static constexpr const char* kGroup = "clamp";
  static constexpr const char* kOption = "--clamp";  // the automatic plan's candidates keep it where given
  // Unset: automatic for point lights, off for spherical lights (the spheres remove the spikes clamping
  // is for: docs/methods/vsl.md).
  std::optional<Clamp> clamp;
  static const OptionTable<ClampSettings>& options();
};

// Kollig & Keller 2004: path-trace what clamping removed, so that the sum is unbiased. Point lights only:
// a sphere's clamp bounds its cone integral, whose residual no compensation path estimates.
struct CompensationSettings {
  static constexpr const char* kGroup = "compensation";
  bool enabled = false;
  uint32_t pathsPerHit = 4;
  static const OptionTable<CompensationSettings>& options();
};

// How a many-light render estimates its caustics (caustics.h).
enum class CausticMode {
  LightTraced,  // by light tracing, where the scene has casters and lights (the default)
  Vpls,         // by the VPLs on the casters and the compensation paths, as all the rest
  LeftOut,      // by neither: the caustics are missing (tests, to show what the split carries; no option)
};

struct CausticsSettings {
  static constexpr const char* kGroup = "caustics";
  static constexpr const char* kOption = "--caustics";  // the automatic plan's candidates keep it where given
  CausticMode mode = CausticMode::LightTraced;
  static const OptionTable<CausticsSettings>& options();
};

// A pixel whose camera ray hits a near mirror (a caustic caster) gathers where its reflection lands
// (through), or on the mirror itself (a few lights in its narrow lobe, their light mostly clamped away).
struct NearMirrorSettings {
  static constexpr const char* kGroup = "near mirrors";
  static constexpr const char* kOption = "--near-mirrors";  // the automatic plan's candidates keep it where given
  bool through = true;
  static const OptionTable<NearMirrorSettings>& options();
};

struct DirectLightSettings {
  static constexpr const char* kGroup = "direct light";
  uint32_t samples = 16;  // light samples per primary hit
  // Pixel samples of the direct light (the first --spp of them gather the lights too); unset: --spp.
  // Where the direct light varies within a pixel far more than the rest (a point light's glint in a
  // near mirror), extra samples of it alone are where a pixel's variance goes for little time.
  std::optional<uint32_t> pixelSamples;
  static const OptionTable<DirectLightSettings>& options();
};

struct ManyLightSettings {
  LightSetSettings lights;
  LightModelSettings model;
  SphericalLightSettings spheres;
  LightSelectionSettings selection;
  RowColumnSettings rowColumn;
  LightcutSettings lightcuts;
  StochasticLightcutSettings stochasticCuts;
  LightTreeSettings lightTree;
  VisibilitySettings visibility;
  ShadowMapSettings shadowMaps;
  ClampSettings clamp;
  CompensationSettings compensation;
  CausticsSettings caustics;
  NearMirrorSettings nearMirrors;
  DirectLightSettings direct;

  static constexpr auto groups() {
    return std::tuple{&ManyLightSettings::lights,       &ManyLightSettings::model,      &ManyLightSettings::spheres,
                      &ManyLightSettings::selection,    &ManyLightSettings::rowColumn,  &ManyLightSettings::lightcuts,
                      &ManyLightSettings::stochasticCuts, &ManyLightSettings::lightTree, &ManyLightSettings::visibility,
                      &ManyLightSettings::shadowMaps,   &ManyLightSettings::clamp,      &ManyLightSettings::compensation,
                      &ManyLightSettings::caustics,     &ManyLightSettings::nearMirrors, &ManyLightSettings::direct};
  }
  // Every group's options, in the order --help lists them.
  static const OptionTable<ManyLightSettings>& options();
};

}  // namespace manylight
