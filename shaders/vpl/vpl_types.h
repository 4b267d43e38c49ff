// Instant radiosity, clamping and compensation: VPLs, primary hits, receivers and the passes' push constants.
#ifndef MANYLIGHT_VPL_TYPES_H
#define MANYLIGHT_VPL_TYPES_H

#include "shared_prelude.h"
#include "scene_types.h"

GPU_NAMESPACE_BEGIN

// Specialization constant ids of the VPL passes.
GPU_CONST SPEC_VISIBILITY_MODE = 1u;       // gather_vpls: VISIBILITY_*
GPU_CONST SPEC_VPL_EMISSION_DIFFUSE = 2u;  // gather_vpls: VPLs emit through their diffuse lobe only

GPU_CONST SPEC_WEIGHTED_RECEIVERS = 3u;    // gather_vpls: receivers are compensation-path vertices

GPU_CONST VISIBILITY_SHADOW_MAP = 0u;
GPU_CONST VISIBILITY_RAY = 1u;
GPU_CONST VISIBILITY_COMPARE = 2u;  // shadow maps for the image, shadow rays to count disagreements
GPU_CONST VISIBILITY_HYBRID = 3u;   // shadow maps, and a shadow ray where the map's 2x2 footprint disagrees

// A virtual point light: a light-path vertex that re-emits the flux arriving at it through its BRDF.
struct Vpl {
  SurfaceRecord surface;
  vec3 incident;  // unit, from the VPL toward where its light came from
  vec3 flux;      // unnormalised: the resolve divides by the number of light paths traced
};
GPU_SIZE(Vpl, 112)

// The first camera-ray hit of one pixel sample: where VPL light is gathered.
struct PrimaryHit {
  SurfaceRecord surface;
  vec3 wo;      // unit, toward the camera
  uint valid;   // 0: the camera ray left the scene
};
GPU_SIZE(PrimaryHit, 104)

// A vertex of a compensation path: VPL light is gathered there on behalf of `pixel`, times `weight`
// (the path's throughput, which includes the (1 - w1) factors).
struct Receiver {
  PrimaryHit hit;
  vec3 weight;
  uint pixel;
};
GPU_SIZE(Receiver, 120)

// trace_compensation.comp: Kollig & Keller's compensation paths from the primary hits of one sample.
struct CompensationPush {
  DeviceAddress scene;
  DeviceAddress hits;          // PrimaryHit[pixelCount]
  DeviceAddress receivers;     // Receiver[capacity]
  DeviceAddress direct;        // vec4[] per pixel: the image's direct accumulation (rgb only)
  DeviceAddress compensation;  // vec4[] per pixel: the compensation term alone (its direct part)
  DeviceAddress counters;
  uint pixelOffset;
  uint pixelCount;
  uint sampleIndex;
  uint seed;
  uint pathsPerHit;
  uint capacity;
  float clampValue;
  uint pad;
};
GPU_SIZE(CompensationPush, 80)

// trace_primary.comp: camera rays for one pixel sample; direct light by next-event estimation.
struct TracePrimaryPush {
  DeviceAddress scene;
  DeviceAddress hits;      // PrimaryHit[pixelCount] for this sample
  DeviceAddress direct;    // vec4[] per pixel: emission + direct light, w = sample count
  DeviceAddress counters;
  uvec2 imageSize;
  uint pixelOffset;
  uint pixelCount;
  uint sampleIndex;
  uint seed;
  uint directSamples;      // light samples per hit
  uint pad;
};
GPU_SIZE(TracePrimaryPush, 64)

// generate_vpls.comp: light paths [pathOffset, pathOffset + pathCount), a VPL at every surface hit.
struct GenerateVplsPush {
  DeviceAddress scene;
  DeviceAddress vpls;      // Vpl[capacity]
  DeviceAddress counters;  // vplCount allocates slots
  uint pathOffset;
  uint pathCount;
  uint capacity;
  uint seed;
  uint maxBounces;         // VPLs per path at most (capacity = pathCount * maxBounces)
  uint rouletteDepth;
};
GPU_SIZE(GenerateVplsPush, 48)

// render_shadow_maps.comp: a mapSize^2 hemi-octahedral depth map per VPL, one ray per texel.
struct ShadowMapPush {
  DeviceAddress scene;
  DeviceAddress vpls;
  DeviceAddress depths;    // float[vplCount][mapSize^2], distance to the first hit (3.4e38: none)
  DeviceAddress counters;
  uint vplOffset;          // first VPL of the batch; depths[0] is its map
  uint vplCount;
  uint mapSize;
  uint pad;
};
GPU_SIZE(ShadowMapPush, 48)

// gather_vpls.comp: every pixel sums the clamped contributions of VPLs [vplOffset, vplOffset + vplCount).
struct GatherPush {
  DeviceAddress scene;
  DeviceAddress vpls;
  DeviceAddress depths;     // maps of the VPLs from depthBaseVpl on
  DeviceAddress hits;       // PrimaryHit[pixelCount], or Receiver[] with WEIGHTED_RECEIVERS
  DeviceAddress indirect;   // vec4[] per pixel: sum of clamped contributions (unnormalised flux)
  DeviceAddress removed;    // vec4[] per pixel: what clamping took away (same units); with
                            // WEIGHTED_RECEIVERS instead the compensation term's own VPL light
  DeviceAddress counters;
  uint pixelOffset;         // hits, indirect and removed are indexed by pixel (receivers: by receiver)
  uint pixelCount;
  uint vplOffset;
  uint vplCount;
  uint depthBaseVpl;
  uint mapSize;
  float clampValue;         // c of min{c, f_r G}; +inf disables clamping
  uint pad;
};
GPU_SIZE(GatherPush, 88)

GPU_NAMESPACE_END
#endif
