// The many-light pipeline: instant radiosity's virtual lights (Keller 1997) with clamping, compensation
// (Kollig & Keller 2004), spherical lights (Hasan et al. 2009) and row-column sampling (Hasan et al.
// 2007), as one renderer whose plan is a declared list of stages run in a straight line. The methods vpl,
// vsl and mrcs are presets of its settings (presets.h); the light model (points | spheres) and the light
// selection (all | row-column) are independent settings, and every combination runs.
//
// A plan is made on the host from the settings, which it reads through a view (settings_view.h: what it
// reads is what applies), and the scene's facts; `explain` prints it, the render runs it.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "render/frame_settings.h"
#include "render/many_light/gather.h"
#include "render/many_light/light_cuts.h"
#include "render/many_light/light_set.h"
#include "render/many_light/settings.h"
#include "render/passes.h"
#include "render/render_output.h"
#include "render/settings_view.h"
#include "scene/gpu_scene.h"
#include "scene/scene_features.h"

namespace manylight {

// The stages, in the order a render runs them. Per sample: once for each pixel sample, before the lights.
// Per batch: for each batch of at most ShadowMaps::kBatch lights of the selection. Host stages run on the
// CPU between passes.
enum class Stage {
  PrimaryHits,        // per sample: trace_primary
  CompensationPaths,  // per sample: trace_compensation
  CausticPaths,       // per sample: trace_caustics
  LightSet,           // generate_vpls, streamed chunk by chunk, or resident (spheres, row-column)
  SphereRadii,        // host: each light's radius, from its k-th nearest light
  NearField,          // host: the near pairs of row-column sampling, listed
  Rows,               // [render_shadow_maps at the row points,] gather_rows
  Clustering,         // host: the columns' clusters and representatives
  LightTree,          // host: lightcuts' light tree over the set
  ShadowMaps,         // per batch: render_shadow_maps
  Gather,             // per batch: gather_vpls
  GatherCompensation, // per batch: gather_compensation
  GatherNear,         // gather_near
  Cuts,               // gather_cuts: each pixel's cut of the light tree
  DirectOnlySamples,  // trace_primary: the pixel samples of direct light alone
  Resolve,            // resolve_image
};

const char* stageName(Stage stage);  // "primary hits"
// The passes a stage records (none for a host stage), from the one table of pass names (passes.h).
std::vector<Pass> stagePasses(Stage stage);

// What a many-light render runs: its stages and each stage's settings, resolved.
struct ManyLightPlan : PlannedImage {
  std::vector<Stage> stages;

  uint32_t samplesPerPixel = 1;         // primary hits per pixel, each gathering every light
  // Primary hits held at once: the samples are traced and gathered in groups of this many, each group
  // gathering the whole light set (a streamed set is generated again, the same lights, for each).
  uint32_t samplesPerGroup = 1;
  uint32_t directOnlyPixelSamples = 0;  // pixel samples of direct light alone, after those
  uint32_t directSamples = 16;          // light samples per primary hit
  uint32_t seed = 1;
  std::optional<gpu::PixelSamples> iterationPixels;  // a progressive iteration's jitter
  bool throughNearMirrors = true;

  LightSetConfig lights;  // count, seed, chunk capacity, residency
  LightModelConfig model;
  uint32_t sphereNeighbours = 10;  // SphereRadii
  VplVisibility visibility = VplVisibility::ShadowMap;
  uint32_t shadowMapSize = 32;
  Clamp clamp;                     // resolved: never unset
  uint32_t clampLightMultiple = 1; // ClampMode::Progressive: the automatic c for this many times the lights
  CausticMode caustics = CausticMode::LightTraced;
  bool causticsApart = false;      // the caustics' light is the CausticPaths stage's (or left out)
  uint32_t compensationPathsPerHit = 4;
  RowColumnSettings rowColumn;     // LightSelection::RowColumn
  LightCutConfig cuts;             // LightSelection::Lightcuts, StochasticLightcuts
  LightSelection selection = LightSelection::All;

  bool has(Stage stage) const;
  uint32_t directPixelSamples() const { return samplesPerPixel + directOnlyPixelSamples; }
  uint32_t sampleGroups() const { return (samplesPerPixel + samplesPerGroup - 1) / samplesPerGroup; }
};

// The most primary hits a pixel.
constexpr uint32_t kMaxManyLightSamplesPerPixel = 1024;
// The device memory the primary hits of a group of samples may take (116 bytes a pixel and sample): half
// of lavapipe's 2 GiB, the rest for the per-pixel sums and the scene. A frame whose single sample passes
// it still renders, one sample a group, where the device has room.
constexpr uint64_t kPrimaryHitsGroupBytes = 1ull << 30;
// Samples a group: as many of `samplesPerPixel` as kPrimaryHitsGroupBytes holds, at least one.
uint32_t primaryHitsGroupSamples(uint32_t width, uint32_t height, uint32_t samplesPerPixel);

// The plan for these settings and this scene (host only). UsageError where the settings contradict each
// other (--direct-spp below --spp; either lightcuts with spherical lights, compensation or shadow maps).
ManyLightPlan planManyLight(const FrameSettings& frame, const SettingsView<ManyLightSettings>& settings,
                            const SceneFeatures& scene, const std::optional<ProgressiveIteration>& iteration = {});

// "per sample: trace_primary; generate_vpls; per 256 lights: render_shadow_maps, gather_vpls; resolve_image"
std::string describePlan(const ManyLightPlan& plan);
// Each stage on a line, with why it runs or what it runs with.
std::string describeStages(const ManyLightPlan& plan);

// The c of min{c, f_r G} the render uses in this scene (+inf: clamping off). Automatic: the f_r G that a
// Lambertian point (f_r = 1/pi) sees from a light at normal incidence at the mean light spacing
// s = sqrt(A / N), A the scene's surface area: c = 1 / (pi s^2) = N / (pi A). Closer lights than one
// spacing are where a single light stands for much more than its share, so they are the spikes; as N
// grows, s shrinks and the clamp fades away, so the estimate converges.
float clampValue(const ManyLightPlan& plan, const SceneSummary& summary);
float automaticClampValue(double lights, double surfaceArea);
nlohmann::json clampJson(float clampValue);  // the number, or "off"

// Runs the plan. Device memory is bounded by the image, a light chunk and the shadow-map batch where the
// lights stream (points, every light); resident light sets (spheres, row-column) hold 76 bytes a light.
// With compensation the output carries the compensation term alone as the layer "compensation", with
// light-traced caustics the caustics as "caustics".
RenderOutput renderManyLight(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const ManyLightPlan& plan,
                             const ProgressFn& progress = {});

}  // namespace manylight
