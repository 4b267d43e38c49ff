// Writing samples and counters: every pass that produces radiance goes through these two functions, so
// a non-finite sample is never written into an image and is always counted.
#ifndef ACCUMULATE_GLSL
#define ACCUMULATE_GLSL
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_EXT_shader_atomic_float : require
#include "lib/common.glsl"

struct SampleCounts {
  uint rays;
  uint nonFinite;
  uint negative;
};

SampleCounts noCounts() { return SampleCounts(0u, 0u, 0u); }

// Adds L and `samples` to the sample count in w to a pixel, or counts it and drops it when not finite.
void accumulateWeighted(Vec4s accumulation, uint pixel, vec3 L, float samples, inout SampleCounts counts) {
  if (!isFinite(L)) {
    counts.nonFinite++;
    return;
  }
  if (any(lessThan(L, vec3(0.0)))) counts.negative++;
  accumulation.v[pixel] += vec4(L, samples);
}
// A new sample of a pixel.
void accumulateSample(Vec4s accumulation, uint pixel, vec3 L, inout SampleCounts counts) {
  accumulateWeighted(accumulation, pixel, L, 1.0, counts);
}
// More light of a sample already counted.
void accumulateLight(Vec4s accumulation, uint pixel, vec3 L, inout SampleCounts counts) {
  accumulateWeighted(accumulation, pixel, L, 0.0, counts);
}

// Adds to a pixel's rgb that other invocations may add to as well (vec4[] per pixel, as floats).
void atomicAddRgb(uint64_t address, uint pixel, vec3 value) {
  Floats f = Floats(address);
  atomicAdd(f.v[pixel * 4u + 0u], value.x);
  atomicAdd(f.v[pixel * 4u + 1u], value.y);
  atomicAdd(f.v[pixel * 4u + 2u], value.z);
}

// One atomic per subgroup instead of one per invocation. Call from uniform control flow (every
// invocation of the dispatch reaches it, in range or not).
void flushCounts(uint64_t countersAddress, SampleCounts counts) {
  uint rays = subgroupAdd(counts.rays);
  uint nonFinite = subgroupAdd(counts.nonFinite);
  uint negative = subgroupAdd(counts.negative);
  if (subgroupElect()) {
    Counters counters = Counters(countersAddress);
    if (rays > 0u) atomicAdd(counters.c.rays, rays);
    if (nonFinite > 0u) atomicAdd(counters.c.nonFiniteSamples, nonFinite);
    if (negative > 0u) atomicAdd(counters.c.negativeSamples, negative);
  }
  if (COUNT_WORK) {
    uint flops = subgroupAdd(countedFlops);
    if (subgroupElect() && flops > 0u) {
      Counters counters = Counters(countersAddress);
      uint before = atomicAdd(counters.c.countedFlopsLow, flops);
      if (before + flops < before) atomicAdd(counters.c.countedFlopsHigh, 1u);  // the low word wrapped
    }
  }
}
#endif
