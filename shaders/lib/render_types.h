// What every method shares: the render counters and the resolve pass.
#ifndef MANYLIGHT_RENDER_TYPES_H
#define MANYLIGHT_RENDER_TYPES_H

#include "lib/shared_prelude.h"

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
  X(uint, nearPairs, vpl)                        /* gather_near: of those, row-column sampling's near field */ \
  X(uint, compensationPaths, compensation)       /* trace_compensation: paths started */                     \
  X(uint, compensationFirstSegmentEnds, compensation) /* ... that ended after their first segment */         \
  X(uint, compensationSegments, compensation)    /* ... segments traced in all */                            \
  X(uint, receiverCount, compensation)           /* ... receivers written (the slot allocator) */            \
  X(uint, receiverPairsContributing, compensation) /* gather_compensation: (receiver, VPL) pairs */           \
  X(uint, receiverPairsClamped, compensation)    /* ... of which clamping reduced */                         \
  X(uint, causticParticles, compensation)        /* trace_caustics: particles emitted toward the casters */  \
  X(uint, causticSplats, compensation)           /* ... that reached the camera from a clamped pair */       \
  X(uint, visibilityCompared, visibility)        /* gather_vpls: pairs checked both ways */                  \
  X(uint, visibilityMismatches, visibility)      /* ... where the shadow map and the shadow ray disagree */  \
  /* Over the compared pairs, the sums of |V_map - V_ray|, of (V_map - V_ray) E and of V_ray E, E the */    \
  /* pair's clamped contribution (r+g+b) before visibility: a map can disagree a little on many pairs */    \
  /* without any pair crossing 0.5. */                                                                      \
  X(float, visibilityAbsDifference, visibility)                                                             \
  X(float, visibilityEnergyDifference, visibility)                                                          \
  X(float, visibilityRayEnergy, visibility)                                                                 \
  /* Floating-point operations counted by a COUNT_WORK pipeline (bench's counting run): a 64-bit sum */    \
  /* kept as two words, the high one bumped when the low one wraps. */                                      \
  X(uint, countedFlopsLow, work)                                                                             \
  X(uint, countedFlopsHigh, work)

#define GPU_COUNTER_FIELD(type, name, group) type name;
struct RenderCounters {
  MANYLIGHT_RENDER_COUNTERS(GPU_COUNTER_FIELD)
};
#undef GPU_COUNTER_FIELD
GPU_SIZE(RenderCounters, 88)

// Specialisation constant of every pass: COUNT_WORK (common.glsl) compiles in the counting of the
// floating-point operations below, where they happen, into countedFlops. Off in every render; bench
// turns it on for one extra run of each case, to say how far each pass is from the FMA peak.
GPU_CONST SPEC_COUNT_WORK = 31u;
// Operations (an fma is two) of the counted pieces of work, each counted from its code:
// a BVH node step (bvh.glsl: two child boxes decoded, 12 fmas, and their slab tests, 6 fmas and 12
// min/max each), a ray-triangle test (Moller-Trumbore: two cross products, four dots, a reciprocal and
// its scalings);
GPU_CONST FLOPS_BVH_NODE = 72u;
GPU_CONST FLOPS_BVH_TRIANGLE = 45u;
// a shadow-map tile's cone walk (render_shadow_maps.comp): a node, its two boxes decoded (24) and tested
// against 5 planes (8 each), and a triangle tested against them (9 + 5 x 15); a listed triangle's
// origin half of Moller-Trumbore (17) and each texel's direction half (29);
GPU_CONST FLOPS_CONE_NODE = 104u;
GPU_CONST FLOPS_CONE_TRIANGLE = 84u;
GPU_CONST FLOPS_LIST_TRIANGLE = 17u;
GPU_CONST FLOPS_LIST_TEXEL = 29u;
// a BRDF evaluation (brdf.glsl's evalBrdf: Lambert alone, or with the GGX lobe: its half vector, two
// Smith terms, D, two Schlick terms for each lobe); a (receiver, point light) pair (light_pair.glsl's lightPair:
// its geometry up to the cosine tests, then G, both ends' frames and the emission, BRDFs apart); a
// shadow-map lookup (its frame, the receiver plane, four texels' directions and reference depths, the
// bilinear weights). What is not counted (the shading of a hit, sampling, the cone integrals of spherical
// lights) makes a pass's share a lower bound.
GPU_CONST FLOPS_BRDF_LAMBERT = 3u;
GPU_CONST FLOPS_BRDF_GLOSSY = 124u;
GPU_CONST FLOPS_PAIR_GEOMETRY = 47u;
GPU_CONST FLOPS_PAIR_POINT = 77u;
GPU_CONST FLOPS_SHADOW_LOOKUP = 189u;

// Which jitter points a render's camera rays take: pixel sample k of a render is point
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
