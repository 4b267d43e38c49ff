// --method pt: the reference path tracer (shaders/pt/trace_paths.comp), the ground truth of this project.
#pragma once
#include <optional>

#include "scene/gpu_scene.h"
#include "gpu/programs.h"
#include "shaders/lib/render_types.h"
#include "render/render_output.h"

namespace manylight {

struct PathTracerSettings {
  uint32_t samplesPerPixel = 64;
  uint32_t seed = 1;
  uint32_t maxDepth = 0;       // path segments from the camera; 0 = unlimited (Russian roulette decides)
  uint32_t rouletteDepth = 3;  // bounces traced before Russian roulette may end a path
  // Bounces whose light point and BRDF direction are Owen-scrambled Sobol' points (--sampler sobol); 0:
  // every random number independent (--sampler independent). Measured on the Cornell box at 128^2 (README):
  // the first bounce gives all of the gain, more give none.
  uint32_t sobolBounces = 2;
  std::optional<gpu::PixelSamples> iterationPixels;  // a progressive iteration's jitter (render_common.h)
};

// Passes: "trace_paths" (one submission per bounded chunk of samples), "resolve_image".
RenderOutput renderPathTraced(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                              const PathTracerSettings& settings, uint32_t width, uint32_t height,
                              const ProgressFn& progress = {});

}  // namespace manylight
