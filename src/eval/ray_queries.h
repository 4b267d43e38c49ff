// Batch ray queries on the device (shaders/eval/trace_rays.comp): the BVH tests' device side and the
// `manylight raybench` measurement of rays per second.
#pragma once
#include <vector>

#include "shaders/eval/eval_types.h"
#include "shaders/lib/render_types.h"
#include "scene/gpu_scene.h"
#include "gpu/programs.h"

namespace manylight {

struct RayBatchResult {
  std::vector<gpu::RayResult> results;
  double gpuMs = 0;
  double countedFlops = 0;  // what the traversal counted: with PipelineLibrary::setCountWork on
};

// mode: gpu::RAY_MODE_CLOSEST and/or gpu::RAY_MODE_ANY. Each ray is traced `repeat` times (benchmark).
RayBatchResult traceRayBatch(VulkanContext& ctx, PipelineLibrary& pipelines, const GpuScene& scene,
                             const std::vector<gpu::RayQuery>& rays, uint32_t mode, uint32_t repeat = 1);

struct RayBenchLine {
  std::string kind;  // "primary (closest hit)", ...
  size_t rays = 0;
  double gpuMs = 0;
  double raysPerSecond = 0;
  // The traversal's work per ray (the host traversal of the same rays, bvh.h: the same steps), and the
  // arithmetic it takes: kTraversalFlopsPerNode and kTraversalFlopsPerTriangle.
  double nodesPerRay = 0;
  double trianglesPerRay = 0;
  double flopsPerRay = 0;
};

// Floating-point operations (an fma is two) of one traversal step and one triangle test in bvh.glsl,
// counted from the code (render_types.h, where the shaders' counting run takes them from too).
constexpr double kTraversalFlopsPerNode = gpu::FLOPS_BVH_NODE;
constexpr double kTraversalFlopsPerTriangle = gpu::FLOPS_BVH_TRIANGLE;

// Coherent camera rays, incoherent rays between random points inside the scene bounds (closest hit), and
// the same as shadow rays (any hit).
std::vector<RayBenchLine> runRayBench(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                                      uint32_t width, uint32_t height, uint32_t repeat);

}  // namespace manylight
