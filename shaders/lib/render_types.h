// What every method shares: the render counters and the resolve pass.
#ifndef MANYLIGHT_RENDER_TYPES_H
#define MANYLIGHT_RENDER_TYPES_H

#include "shared_prelude.h"

GPU_NAMESPACE_BEGIN

// Render-wide counters, written with atomics. The host reads and zeroes them after every submission and
// sums them in 64 bits, so they never wrap.
struct RenderCounters {
  uint nonFiniteSamples;
  uint negativeSamples;
  uint rays;
  uint vplCount;             // generate_vpls: VPLs written into this batch (the slot allocator)
  uint pairsContributing;    // gather_vpls: (pixel, VPL) pairs with a non-zero unclamped contribution
  uint pairsClamped;         // ... of which clamping reduced
  uint visibilityCompared;   // gather_vpls with VISIBILITY_COMPARE: pairs checked both ways
  uint visibilityMismatches; // ... where the shadow map and the shadow ray disagree
  uint compensationPaths;    // trace_compensation: paths started
  uint compensationFirstSegmentEnds;  // ... that ended after their first segment
  uint compensationSegments; // ... segments traced in all
  uint receiverCount;        // ... receivers written (the slot allocator)
  // gather_vpls with VISIBILITY_COMPARE, over the compared pairs (float atomics): the sum of
  // |V_map - V_ray|, of (V_map - V_ray) * E and of V_ray * E, E = the pair's clamped contribution (r+g+b)
  // before visibility. A map can disagree a little on many pairs without any pair crossing 0.5.
  float visibilityAbsDifference;
  float visibilityEnergyDifference;
  float visibilityRayEnergy;
};
GPU_SIZE(RenderCounters, 60)

// resolve_image.comp: (accumulation + secondary * secondaryScale) / count -> linear RGBA float image.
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
