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

struct PathTracerSettings {
  static constexpr const char* kGroup = "path tracer";
  uint32_t maxDepth = 0;  // path segments from the camera; 0 = unlimited (Russian roulette decides)
  Sampler sampler = Sampler::Sobol;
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
};

PathTracerPlan planPathTracer(const FrameSettings& frame, const PathTracerSettings& settings,
                              const std::optional<ProgressiveIteration>& iteration);
// "trace_paths (64 spp), resolve_image"
std::string describePlan(const PathTracerPlan& plan);

RenderOutput renderPathTraced(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const PathTracerPlan& plan,
                              const ProgressFn& progress = {});

}  // namespace manylight
