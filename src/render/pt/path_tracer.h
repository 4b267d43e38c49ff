// --method pt: the reference path tracer (shaders/pt/trace_paths.comp), the ground truth of this project.
// Its plan is two passes: trace_paths (one submission per bounded chunk of samples), then resolve_image.
#pragma once
#include <optional>
#include <string>

#include "render/frame_settings.h"
#include "render/passes.h"
#include "render/render_output.h"
#include "scene/gpu_scene.h"
#include "gpu/programs.h"
#include "shaders/lib/render_types.h"

namespace manylight {

enum class Sampler { Sobol, Independent };
// How next-event estimation chooses a light: by power alone, or the finite lights through the emitter
// tree (scene/emitter_tree.h) by their importance at the shading point; auto, the tree where the scene has
// kLightTreeMinLights finite lights or more and its brightest 1 % carry less than kLightTreeMaxBrightestShare
// of their power (where a few lights carry most of it, power sampling finds them at less cost:
// docs/methods/pt.md measures both cases).
enum class LightSampler { Auto, Power, Tree };
constexpr uint32_t kLightTreeMinLights = 64;
constexpr float kLightTreeMaxBrightestShare = 0.5f;

struct PathTracerSettings {
  static constexpr const char* kGroup = "path tracer";
  uint32_t maxDepth = 0;  // path segments from the camera; 0 = unlimited (Russian roulette decides)
  Sampler sampler = Sampler::Sobol;
  LightSampler lightSampler = LightSampler::Auto;
  static const OptionTable<PathTracerSettings>& options();
};

constexpr uint32_t kDefaultPathTracerSpp = 64;

// What a path-traced render runs.
struct PathTracerPlan : PlannedImage {
  static constexpr Pass kPasses[] = {Pass::TracePaths, Pass::ResolveImage};
  uint32_t samplesPerPixel = kDefaultPathTracerSpp;
  uint32_t seed = 1;
  uint32_t maxDepth = 0;
  uint32_t rouletteDepth = 3;  // bounces traced before Russian roulette may end a path
  // Bounces whose light point and BRDF direction are Owen-scrambled Sobol' points (Sampler::Sobol); 0:
  // every random number independent. Measured on the Cornell box at 128^2 (docs/methods/pt.md): the
  // first bounce gives all of the gain, more give none.
  uint32_t sobolBounces = 2;
  std::optional<gpu::PixelSamples> iterationPixels;  // a progressive iteration's jitter (render_common.h)
  bool lightTree = false;  // next-event estimation draws finite lights through the emitter tree
  std::string lightSamplerReason;  // why (--light-sampler auto), or "" where the user chose
};

PathTracerPlan planPathTracer(const FrameSettings& frame, const PathTracerSettings& settings, const SceneFeatures& scene,
                              const std::optional<ProgressiveIteration>& iteration);
// Sets plan.lightTree (and, for LightSampler::Auto, its reason) from the setting and the scene.
void chooseLightSampler(PathTracerPlan& plan, LightSampler sampler, const SceneFeatures& scene);
// "trace_paths (64 spp, lights by power: 2 emitters, fewer than 64), resolve_image"
std::string describePlan(const PathTracerPlan& plan);

RenderOutput renderPathTraced(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const PathTracerPlan& plan,
                              const ProgressFn& progress = {});

}  // namespace manylight
