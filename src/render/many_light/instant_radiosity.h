// --method vpl: instant radiosity with clamping. Direct light by next-event estimation as in the path
// tracer; indirect light from virtual point lights deposited along light paths, seen through
// compute-rendered shadow maps (or exact shadow rays), each contribution clamped as the seed writes it.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "render/many_light/caustics.h"
#include "render/many_light/gather.h"
#include "scene/gpu_scene.h"
#include "render/many_light/light_set.h"
#include "gpu/programs.h"
#include "render/render_output.h"
#include "render/many_light/sphere_radii.h"

namespace manylight {

enum class ClampMode { Automatic, Off, Fixed };

struct InstantRadiositySettings {
  uint32_t targetVpls = 4096;     // light paths are traced until at least this many VPLs exist
  ClampMode clampMode = ClampMode::Automatic;
  float clampValue = 0;           // ClampMode::Fixed: c of min{c, f_r G}
  uint32_t clampLightMultiple = 1;  // ClampMode::Automatic: c for this many times targetVpls (--clamp progressive)
  bool diffuseEmission = false;   // VPLs emit through their Lambertian lobe only
  // Virtual spherical lights (--method vsl, mrcs --light-model vsl): the whole light set resident, each
  // light's radius the distance to its vslNeighbours-th nearest light, its contribution a cone integral
  // estimated with vslSamples directions per strategy (vsl.glsl).
  bool sphericalLights = false;
  uint32_t vslNeighbours = kDefaultVslNeighbours;
  uint32_t vslSamples = 1;
  VplVisibility visibility = VplVisibility::ShadowMap;
  uint32_t shadowMapSize = 32;    // texels per side of each VPL's hemi-octahedral depth map
  uint32_t samplesPerPixel = 1;   // primary hits per pixel, each gathering every VPL
  uint32_t directSamples = 16;    // light samples per primary hit for the direct light
  // Pixel samples of direct light only, after the samplesPerPixel that also gather the lights (--direct-spp
  // is their sum): each costs a camera ray and its light samples. Where the direct light varies within a
  // pixel far more than the rest (a point light's glint in a near-mirror), that is where a pixel's
  // variance goes for little time (README).
  uint32_t directOnlyPixelSamples = 0;
  uint32_t directPixelSamples() const { return samplesPerPixel + directOnlyPixelSamples; }
  uint32_t seed = 1;
  std::optional<gpu::PixelSamples> iterationPixels;  // a progressive iteration's jitter (render_common.h)
  bool compensate = false;        // add back what clamping removed (Kollig & Keller 2004): unbiased
  uint32_t compensateSpp = 4;     // compensation paths per primary hit
  CausticMode caustics = CausticMode::LightTraced;  // --caustics: light-traced where the scene has casters
  // --near-mirrors: a pixel whose camera ray hits a near mirror (a caustic caster) gathers where its
  // reflection lands (through), or on the mirror itself (gather: a few lights in its narrow lobe, their
  // light mostly clamped away). PrimaryHit in vpl_types.h.
  bool throughNearMirrors = true;
  uint32_t lightChunkCapacity = kDefaultLightChunkCapacity;  // VPLs per chunk of the streamed light set
};

// The stages of a render, in order: each is a pass name (its timestamp label and stats key).
enum class IrStage { PrimaryHits, CompensationPaths, CausticPaths, ShadowMaps, GatherPixels, GatherReceivers };
struct InstantRadiosityPlan {
  std::vector<IrStage> perSample;    // for each pixel sample, before the lights
  bool sphereRadii = false;          // the whole light set first, then its spheres' radii (host)
  std::vector<IrStage> perMapBatch;  // then, for each chunk of the light set, per ShadowMaps::kBatch lights
};

// Which stages the settings call for (host only: no device); lightTracedCaustics: the Caustics stage
// runs (lightTracesCaustics: the scene has casters and lights, and the settings light-trace them).
InstantRadiosityPlan planInstantRadiosity(const InstantRadiositySettings& settings, bool lightTracedCaustics = false);
const char* stageName(IrStage stage);
// "per sample: trace_primary; per 256 lights: render_shadow_maps, gather_vpls; then resolve_image"
std::string describePlan(const InstantRadiosityPlan& plan);

// The gather's settings for a render of these settings with clamp c in this scene.
GatherSettings gatherSettings(const InstantRadiositySettings& settings, float clamp, const GpuScene& scene);

// The spheres' statistics (method_stats: vsl_neighbours, vsl_radius_ms, vsl_median_radius, ...).
void addSphereRadii(nlohmann::json& stats, const InstantRadiositySettings& settings, const SphereRadiiStats& radii);

class ParsedOptions;
struct MethodRun;
// The settings of a vpl or vsl render as JSON (`clampValue`: the c the render used, or null before it):
// what both share, plus the compensation's (point lights) or the spheres' (spherical lights).
nlohmann::json instantRadiositySettingsJson(const InstantRadiositySettings& settings, const ParsedOptions& options,
                                            const nlohmann::json& clampValue);
// Renders with these settings and returns the image with its settings JSON (the vpl and vsl methods' run).
MethodRun runInstantRadiosity(const InstantRadiositySettings& settings, const ParsedOptions& options,
                              VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t width,
                              uint32_t height, const ProgressFn& progress);
// The settings --method vpl's options give (UsageError on a bad value); the other many-light methods
// read the same options.
InstantRadiositySettings instantRadiositySettings(const ParsedOptions& options);

// Automatic c: the f_r G that a Lambertian point (f_r = 1/pi) sees from a VPL at normal incidence at the
// mean VPL spacing s = sqrt(A / N), A the scene's surface area: c = 1 / (pi s^2) = N / (pi A). Closer VPLs
// than one spacing are where a single VPL stands for much more than its share of the light, so they are
// the spikes; as N grows, s shrinks and the clamp fades away, so the estimate converges.
float automaticClampValue(double lights, double surfaceArea);

// The c a render will use (+inf when clamping is off).
float effectiveClampValue(const InstantRadiositySettings& settings, const SceneSummary& summary);
// A clamp as the stats and settings write it: the number, or "off".
nlohmann::json clampJson(float clampValue);

// Runs the plan: its per-sample stages, then the light set (generate_vpls, streamed chunk by chunk) with
// the per-batch stages over each chunk, finally resolve_image. Device memory is bounded by the image, a
// chunk and the shadow-map batch, not by targetVpls. Spherical lights need every light's neighbours
// first: the light set is then resident (76 bytes a light), radii are assigned once it is complete, and
// the per-batch stages run over its chunks after that. With compensation the output carries the
// compensation term alone as the layer "compensation".
RenderOutput renderInstantRadiosity(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                                    const InstantRadiositySettings& settings, uint32_t width, uint32_t height,
                                    const ProgressFn& progress = {});

}  // namespace manylight
