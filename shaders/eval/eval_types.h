// The evaluation passes: ray batches (raybench, BVH tests) and the BRDF probe (BRDF tests).
#ifndef MANYLIGHT_EVAL_TYPES_H
#define MANYLIGHT_EVAL_TYPES_H

#include "lib/shared_prelude.h"

GPU_NAMESPACE_BEGIN

// trace_rays.comp: closest-hit and any-hit queries for tests and the ray benchmark.
struct RayQuery {
  vec3 origin;
  float tMax;
  vec3 direction;
  float pad;
};
GPU_SIZE(RayQuery, 32)

struct RayResult {
  float t;          // closest hit distance, or -1 for a miss
  uint triangle;    // closest triangle (BVH order), or NO_LIGHT for a miss
  uint occluded;    // any-hit answer for (0, tMax); with RAY_MODE_REFLECT, the secondary ray's hit
  uint pad;
};
GPU_SIZE(RayResult, 16)

GPU_CONST RAY_MODE_CLOSEST = 1u;
GPU_CONST RAY_MODE_ANY = 2u;
// After the closest hit, leave the surface by the robust offset along the reflected direction; `occluded`
// then says whether that secondary ray hit anything (on a lone plane: self-intersection, i.e. acne).
GPU_CONST RAY_MODE_REFLECT = 4u;

struct TraceRaysPush {
  DeviceAddress scene;
  DeviceAddress rays;     // RayQuery[]
  DeviceAddress results;  // RayResult[]
  DeviceAddress counters; // RenderCounters: the counted traversal work (a COUNT_WORK pipeline)
  uint rayCount;
  uint mode;              // RAY_MODE_* bits
  uint repeat;            // trace each ray this many times (benchmark)
  uint pad;
};
GPU_SIZE(TraceRaysPush, 48)

// fma_peak.comp: the device's fused multiply-add throughput, the limit a kernel's arithmetic is held
// against (`manylight raybench`, `bench`).
struct FmaPeakPush {
  DeviceAddress results;  // float per invocation, so the arithmetic is not dead code
  uint invocations;
  uint iterations;        // each does FMA_PEAK_FMAS_PER_ITERATION fmas per invocation
  float multiplier;       // not known when the pipeline is compiled: the loop cannot fold
  uint pad;
};
GPU_SIZE(FmaPeakPush, 24)
GPU_CONST FMA_PEAK_FMAS_PER_ITERATION = 32u;  // eight independent vec4 chains

// brdf_probe.comp: Monte Carlo moments of the BRDF for one (material, outgoing direction) per thread.
struct BrdfProbeInput {
  vec3 wo;            // outgoing direction in the shading frame (z = normal)
  float roughness;
  vec3 baseColor;
  float metallic;
  float specularFactor;
  float anisotropyStrength;
  uint sampleCount;
  uint seed;
  // BRDF_PROBE_* kind: the BRDF, or glass.glsl's interface of index ratio `eta` (the far side's over wo's)
  // or thin sheet of index `eta`, sampled as light paths do (importance: its albedo is at most 1).
  uint kind;
  float eta;
  uvec2 pad;
};
GPU_SIZE(BrdfProbeInput, 64)
GPU_CONST BRDF_PROBE_BRDF = 0u;
GPU_CONST BRDF_PROBE_GLASS = 1u;
GPU_CONST BRDF_PROBE_THIN_GLASS = 2u;

struct BrdfProbeOutput {
  vec3 albedoSampled;    // E[f cos / pdf] over BRDF samples (a lost sample counts as 0)
  float pdfIntegral;     // ∫ pdf dω, by uniform sphere sampling
  vec3 albedoUniform;    // ∫ f |cos| dω, by uniform sphere sampling (independent of the sampler)
  float lostFraction;    // share of BRDF samples that left the hemisphere (pdf 0): ∫ pdf = 1 - this
  uint nonFinite;        // samples with a non-finite or negative value
  uint pad0;
  uint pad1;
  uint pad2;
};
GPU_SIZE(BrdfProbeOutput, 48)

// Histogram of sampled directions against the pdf (chi-square test).
GPU_CONST BRDF_HIST_THETA = 16u;
GPU_CONST BRDF_HIST_PHI = 32u;

GPU_CONST BRDF_PROBE_MOMENTS = 0u;    // threadsPerProbe threads per probe: one BrdfProbeOutput each
GPU_CONST BRDF_PROBE_HISTOGRAM = 1u;  // threadsPerProbe threads per probe: count sampled directions per bin
GPU_CONST BRDF_PROBE_EXPECTED = 2u;   // one thread per (probe, bin): integrate the pdf over the bin

struct BrdfProbePush {
  DeviceAddress inputs;     // BrdfProbeInput[]
  DeviceAddress outputs;    // BrdfProbeOutput[probeCount][threadsPerProbe]
  DeviceAddress histogram;  // uint[probeCount][THETA*PHI], counts of sampled directions
  DeviceAddress expected;   // float[probeCount][THETA*PHI], probability of each bin by the pdf
  uint probeCount;
  uint mode;                // BRDF_PROBE_*
  uint threadsPerProbe;     // moments, histogram: each thread draws sampleCount / threadsPerProbe samples
  uint pad;
};
GPU_SIZE(BrdfProbePush, 48)

// vsl_probe.comp: the virtual spherical light's cone integral (shaders/many_light/vsl.glsl) for one
// configuration of a receiver x and a light p, estimated as the renderer does, and integrated by brute force.
struct VslProbeEnd {
  vec3 position;
  vec3 normal;          // shading normal
  vec3 tangent;         // anisotropy direction, orthogonal to the normal
  vec3 fixedDirection;  // world, unit: the receiver's wo (toward the camera), the light's incident direction
  vec3 baseColor;
  float metallic;
  vec2 alpha;           // GGX alpha along the tangent and the bitangent
  float specular;
  uint diffuseOnly;     // 1: the lobe is the BRDF's diffuse part only
};
GPU_SIZE(VslProbeEnd, 80)

struct VslProbeInput {
  VslProbeEnd receiver;
  VslProbeEnd light;
  float radius;
  uint samplesPerStrategy;  // S of the estimator
  uint estimatesPerThread;  // independent estimates each thread sums
  uint seed;
};
GPU_SIZE(VslProbeInput, 176)

struct VslProbeOutput {
  vec3 sum;         // of the estimates of Int f_r(x) cos f_r(p) cos dw / (pi r^2)
  uint nonFinite;   // estimates or integrand samples that were not finite
  vec3 sumSquares;  // of the estimates, per channel
  uint negative;    // estimates with a negative channel
};
GPU_SIZE(VslProbeOutput, 32)

GPU_CONST VSL_PROBE_ESTIMATE = 0u;    // threadsPerProbe threads per probe: one VslProbeOutput each
GPU_CONST VSL_PROBE_QUADRATURE = 1u;  // quadratureSize threads per probe: a row of the midpoint rule each

struct VslProbePush {
  DeviceAddress inputs;      // VslProbeInput[]
  DeviceAddress outputs;     // VslProbeOutput[probeCount][threadsPerProbe]
  DeviceAddress quadrature;  // vec4[probeCount][quadratureSize]: each theta row's share of the integral
  uint probeCount;
  uint mode;                 // VSL_PROBE_*
  uint threadsPerProbe;
  uint quadratureSize;       // N: an N x N grid in (theta, phi) over the cone
};
GPU_SIZE(VslProbePush, 40)

GPU_NAMESPACE_END
#endif
