#include "eval/ray_queries.h"

#include <random>

#include "gpu/pass_runner.h"
#include "render/render_common.h"

namespace manylight {

RayBatchResult traceRayBatch(VulkanContext& ctx, PipelineLibrary& pipelines, const GpuScene& scene,
                             const std::vector<gpu::RayQuery>& rays, uint32_t mode, uint32_t repeat) {
  // Specialised to the scene's features, as every render pass is: a scene without cut-outs traverses
  // without their test.
  const Pipeline& pipeline = pipelines.get("trace_rays", sceneFeatureConstants(scene));
  Buffer rayBuffer = createBufferWith<gpu::RayQuery>(ctx, rays, "ray queries");
  Buffer resultBuffer = createBuffer(ctx, sizeof(gpu::RayResult) * std::max<size_t>(rays.size(), 1), "ray results");
  PassRunner runner(ctx);
  CounterBuffer counters(ctx, runner);
  constexpr uint32_t kRaysPerDispatch = 1u << 20;
  RayBatchResult out;
  for (uint32_t first = 0; first < rays.size(); first += kRaysPerDispatch) {
    uint32_t count = std::min<uint32_t>(kRaysPerDispatch, uint32_t(rays.size()) - first);
    out.gpuMs += runner.run("trace_rays", [&](VkCommandBuffer cmd) {
      gpu::TraceRaysPush push{scene.sceneData.address, rayBuffer.address + first * sizeof(gpu::RayQuery),
                              resultBuffer.address + first * sizeof(gpu::RayResult), counters.address(), count, mode,
                              repeat, 0};
      dispatch(cmd, pipeline, count, push, scene.sceneTexels.set());
    });
  }
  out.results = downloadAll<gpu::RayResult>(ctx, resultBuffer, rays.size());
  for (const PassTiming& p : runner.timings()) out.countedFlops += p.countedFlops;
  return out;
}

namespace {

std::vector<gpu::RayQuery> cameraRays(const gpu::Camera& cam, uint32_t width, uint32_t height) {
  std::vector<gpu::RayQuery> rays;
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) {
      float sx = ((x + 0.5f) / width * 2 - 1) * cam.tanHalfFovY * cam.aspect;
      float sy = -((y + 0.5f) / height * 2 - 1) * cam.tanHalfFovY;
      rays.push_back({cam.position, INFINITY, glm::normalize(cam.forward + sx * cam.right + sy * cam.up), 0});
    }
  return rays;
}

std::vector<gpu::RayQuery> randomSegments(glm::vec3 lo, glm::vec3 hi, size_t count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  auto point = [&] { return lo + (hi - lo) * glm::vec3(u(rng), u(rng), u(rng)); };
  std::vector<gpu::RayQuery> rays;
  for (size_t i = 0; i < count; ++i) {
    glm::vec3 a = point(), b = point();
    float len = glm::length(b - a);
    rays.push_back({a, len, (b - a) / len, 0});
  }
  return rays;
}

}  // namespace

std::vector<RayBenchLine> runRayBench(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                                      uint32_t width, uint32_t height, uint32_t repeat) {
  setImageSize(ctx, scene, width, height);
  auto primary = cameraRays(scene.data.camera, width, height);
  auto segments = randomSegments(scene.data.boundsMin, scene.data.boundsMax, size_t(width) * height);
  struct Case {
    const char* kind;
    const std::vector<gpu::RayQuery>* rays;
    uint32_t mode;
  };
  std::vector<RayBenchLine> lines;
  traceRayBatch(ctx, pipelines, scene, primary, gpu::RAY_MODE_CLOSEST, 1);  // warm-up: compile, first touch
  for (Case c : {Case{"primary, closest hit", &primary, gpu::RAY_MODE_CLOSEST},
                 Case{"random segments, closest hit", &segments, gpu::RAY_MODE_CLOSEST},
                 Case{"random segments, any hit", &segments, gpu::RAY_MODE_ANY}}) {
    RayBatchResult r = traceRayBatch(ctx, pipelines, scene, *c.rays, c.mode, repeat);
    double rays = double(c.rays->size()) * repeat;
    RayBenchLine line{c.kind, c.rays->size() * repeat, r.gpuMs, rays / (r.gpuMs * 1e-3)};
    // The work per ray from the host traversal of a sample of the same rays.
    const size_t sampled = std::min<size_t>(c.rays->size(), 16384);
    TraversalCounts counts;
    for (size_t i = 0; i < sampled; ++i) {
      const gpu::RayQuery& ray = (*c.rays)[i * (c.rays->size() / sampled)];
      HostHit hit;
      traceHost(scene.bvh, scene.ordered, ray.origin, ray.direction, ray.tMax, c.mode == gpu::RAY_MODE_ANY, hit, &counts);
    }
    line.nodesPerRay = double(counts.nodes) / double(sampled);
    line.trianglesPerRay = double(counts.triangles) / double(sampled);
    line.flopsPerRay = line.nodesPerRay * kTraversalFlopsPerNode + line.trianglesPerRay * kTraversalFlopsPerTriangle;
    lines.push_back(line);
  }
  return lines;
}

}  // namespace manylight
