// What every method shares: the render counters and the resolve pass.
#ifndef MANYLIGHT_RENDER_TYPES_H
#define MANYLIGHT_RENDER_TYPES_H

#include "shared_prelude.h"

GPU_NAMESPACE_BEGIN

// Every render counter, declared once: X(type, name, group). Shaders add to them with atomics; the host
// sums them after every wait in 64 bits (uint) or double (float), so they never wrap, and the stats
// report them in "counters", by group, under their names in snake_case. The struct, the host's totals,
// its drain and its JSON all come from this list: a new counter is one line here and its atomicAdd.
// Groups: render (every method), vpl, compensation, visibility (--visibility compare).
#define MANYLIGHT_RENDER_COUNTERS(X)                                                                        \
  X(uint, nonFiniteSamples, render)              /* samples dropped as NaN or Inf */                         \
  X(uint, negativeSamples, render)               /* samples with a negative channel */                       \
  X(uint, rays, render)                          /* rays traced, shadow rays included */                     \
  X(uint, vplCount, vpl)                         /* generate_vpls: VPLs written (the slot allocator) */      \
  X(uint, pairsContributing, vpl)                /* gather_vpls: (pixel, VPL) pairs with a contribution */   \
  X(uint, pairsClamped, vpl)                     /* ... of which clamping reduced */                         \
  X(uint, compensationPaths, compensation)       /* trace_compensation: paths started */                     \
  X(uint, compensationFirstSegmentEnds, compensation) /* ... that ended after their first segment */         \
  X(uint, compensationSegments, compensation)    /* ... segments traced in all */                            \
  X(uint, receiverCount, compensation)           /* ... receivers written (the slot allocator) */            \
  X(uint, receiverPairsContributing, compensation) /* gather_compensation: (receiver, VPL) pairs */           \
  X(uint, receiverPairsClamped, compensation)    /* ... of which clamping reduced */                         \
  X(uint, visibilityCompared, visibility)        /* gather_vpls: pairs checked both ways */                  \
  X(uint, visibilityMismatches, visibility)      /* ... where the shadow map and the shadow ray disagree */  \
  /* Over the compared pairs, the sums of |V_map - V_ray|, of (V_map - V_ray) E and of V_ray E, E the */    \
  /* pair's clamped contribution (r+g+b) before visibility: a map can disagree a little on many pairs */    \
  /* without any pair crossing 0.5. */                                                                      \
  X(float, visibilityAbsDifference, visibility)                                                             \
  X(float, visibilityEnergyDifference, visibility)                                                          \
  X(float, visibilityRayEnergy, visibility)

#define GPU_COUNTER_FIELD(type, name, group) type name;
struct RenderCounters {
  MANYLIGHT_RENDER_COUNTERS(GPU_COUNTER_FIELD)
};
#undef GPU_COUNTER_FIELD
GPU_SIZE(RenderCounters, 68)

// Which jitter points a render's camera rays take (issue 16): pixel sample k of a render is point
// first + k of one low-discrepancy sequence per pixel, rotated by a hash of `seed` (integrator.glsl's
// pixelJitter). A progressive run keeps one seed for all its iterations and counts their samples on, so
// the pixel samples of all its iterations together are stratified; another seed (an independent render,
// a merge input) rotates every pixel's sequence independently.
struct PixelSamples {
  uint seed;
  uint first;
};
GPU_SIZE(PixelSamples, 8)

// resolve_image.comp: accumulation / count + secondary * secondaryScale -> linear RGBA float image.
struct ResolvePush {
  DeviceAddress accumulation;  // vec4[]: rgb sum, w = sample count
  DeviceAddress secondary;     // vec4[] added after scaling (VPL light, unnormalised), or 0 for none
  DeviceAddress image;         // vec4[]
  uint pixelCount;
  float secondaryScale;
};
GPU_SIZE(ResolvePush, 32)

GPU_NAMESPACE_END
#endif
