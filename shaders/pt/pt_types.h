// The path tracer's pass.
#ifndef MANYLIGHT_PT_TYPES_H
#define MANYLIGHT_PT_TYPES_H

#include "lib/render_types.h"

GPU_NAMESPACE_BEGIN

// trace_paths.comp: one path per image pixel of [pixelOffset, pixelOffset + pixelCount) for sample
// `sampleIndex` (the camera's film maps image pixels to the frame's: film.glsl).
struct PathTracePush {
  DeviceAddress scene;         // SceneData
  DeviceAddress accumulation;  // vec4[] per pixel: rgb sum of finite samples, w = their count
  DeviceAddress counters;      // RenderCounters
  uint pixelOffset;
  uint pixelCount;
  uint sampleIndex;
  uint seed;
  uint maxDepth;       // 0 = unlimited (Russian roulette ends paths)
  uint rouletteDepth;  // bounces before Russian roulette starts
  PixelSamples pixelSamples;  // sample sampleIndex is their point first + sampleIndex
  uint sobolBounces;  // bounces whose light point and BRDF direction are scrambled Sobol' points; 0 = none
  uint pad;           // to the 8-byte alignment of the addresses
};
GPU_SIZE(PathTracePush, 64)

GPU_NAMESPACE_END
#endif
