// The device's peak fused multiply-add rate (shaders/eval/fma_peak.comp): what `raybench` and `bench`
// hold each kernel's arithmetic against.
#pragma once
#include "gpu/programs.h"

namespace manylight {

// GFLOP/s, an FMA counted as two floating-point operations; the best of three timed dispatches.
double measureFmaPeakGflops(VulkanContext& ctx, PipelineLibrary& pipelines);

}  // namespace manylight
