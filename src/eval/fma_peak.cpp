#include "eval/fma_peak.h"

#include <algorithm>

#include "gpu/buffers.h"
#include "shaders/eval/eval_types.h"
#include "gpu/pass_runner.h"

namespace manylight {

double measureFmaPeakGflops(VulkanContext& ctx, PipelineLibrary& pipelines) {
  // 64k invocations x 2048 iterations x 32 fmas: 8.6 G FMAs, about half a second on lavapipe here.
  constexpr uint32_t kInvocations = 1u << 16, kIterations = 2048;
  const Pipeline& pipeline = pipelines.get("fma_peak");
  Buffer results = createBuffer(ctx, sizeof(float) * kInvocations, "fma peak results");
  PassRunner runner(ctx);
  double bestMs = 0;
  for (int run = 0; run < 4; ++run) {  // the first run warms up (the JIT, first touch of the buffer)
    double ms = runner.run("fma_peak", [&](VkCommandBuffer cmd) {
      dispatch(cmd, pipeline, kInvocations, gpu::FmaPeakPush{results.address, kInvocations, kIterations, 0.999f, 0});
    });
    if (run > 0) bestMs = bestMs == 0 ? ms : std::min(bestMs, ms);
  }
  const double flops = 2.0 * kInvocations * double(kIterations) * gpu::FMA_PEAK_FMAS_PER_ITERATION;
  return flops / (bestMs * 1e-3) * 1e-9;
}

}  // namespace manylight
