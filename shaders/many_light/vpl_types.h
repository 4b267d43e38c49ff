// Instant radiosity, clamping and compensation: VPLs, primary hits, receivers and the passes' push constants.
#ifndef MANYLIGHT_VPL_TYPES_H
#define MANYLIGHT_VPL_TYPES_H

#include "lib/render_types.h"
#include "lib/scene_types.h"

GPU_NAMESPACE_BEGIN

// Specialization constant ids of the VPL passes.
GPU_CONST SPEC_VISIBILITY_MODE = 1u;       // gather_vpls: VISIBILITY_*
GPU_CONST SPEC_VPL_EMISSION_DIFFUSE = 2u;  // gather_vpls: VPLs emit through their diffuse lobe only

GPU_CONST SPEC_WEIGHTED_RECEIVERS = 3u;    // gather_vpls: receivers are compensation-path vertices
GPU_CONST SPEC_SPHERICAL_LIGHTS = 4u;      // gather_vpls, gather_rows: lights are virtual spherical lights
GPU_CONST SPEC_VSL_SAMPLES = 5u;           // gather_vpls, gather_rows: VSL directions per sampling strategy

GPU_CONST VISIBILITY_SHADOW_MAP = 0u;
GPU_CONST VISIBILITY_RAY = 1u;
GPU_CONST VISIBILITY_COMPARE = 2u;  // shadow maps for the image, shadow rays to count disagreements
GPU_CONST VISIBILITY_HYBRID = 3u;   // shadow maps, and a shadow ray where the map's 2x2 footprint disagrees

// A light of a light set, compact (76 bytes; the full SurfaceRecord form was 112): what the visibility
// and gather stages fetch for every (receiver, light) pair. A virtual point light is a light-path vertex
// that re-emits the flux arriving at it through its BRDF. Position, shading normal and flux stay 32-bit
// floats (positions far from the origin, every contribution's cosine, flux sums); the other directions are
// octahedral 2 x 16 bits (packing.glsl: 2e-5 rad at worst), the material 16-bit: colours and weights as
// unorm16 where they lie in [0, 1], the specular colour (which may exceed 1) and roughness as halves.
struct LightRecord {
  vec3 position;
  vec3 normal;                  // shading normal: the emission lobe's frame
  vec3 flux;                    // unnormalised: the resolve divides by the number of light paths traced
  uint geometricNormal;         // octahedral: the lit side, where the light's rays start
  uint tangent;                 // octahedral: the anisotropy direction
  uint incident;                // octahedral: toward where the light came from
  uint baseColorRG;             // unorm16 x 2
  uint baseColorBMetallic;      // unorm16 x 2
  uint specularColorRG;         // half x 2
  uint specularColorBSpecular;  // half x 2
  uint alpha;                   // half x 2: GGX alpha along the tangent and the bitangent
  float radius;                 // virtual spherical lights: the sphere's (the light set assigns it; 0 before)
  uint key;                     // light path index * maxBounces + bounce: names the light whatever its slot,
                                // | LIGHT_KEY_CAUSTIC
};
GPU_SIZE(LightRecord, 76)

// Set in a LightRecord's key when the light lies on a caustic caster (isCausticCaster): its light on a
// primary hit that is no caster is a caustic's. Bit 31: path * maxBounces stays below 2^29, and a key's
// bounce, key % maxBounces (a power of two), does not see it.
GPU_CONST LIGHT_KEY_CAUSTIC = 0x80000000u;

// One light of a selection, and its weight in the sum (the visibility and gather stages read a list of
// these; no list is the contiguous range firstLight + e with weight 1).
struct LightEntry {
  uint light;  // index in the light set: chunk light >> chunkShift, slot light & (chunk capacity - 1)
  float weight;
};
GPU_SIZE(LightEntry, 8)

// Where a pixel sample gathers VPL light, and what it sees of it. Its first camera-ray hit, or, where that
// hit is a near mirror (a caustic caster, isCausticCaster) and trace_primary follows mirrors
// (TracePrimaryPush::throughNearMirrors), the first surface its reflection reaches: a near mirror's lobe
// is too narrow for any finite light set (a mirror pixel sees the few lights in its reflected cone, and
// the gather's clamp takes most of their light away), so the pixel sees the gather of the surface it
// reflects, times the mirrors' BRDF x cos / pdf (`weight`), as a path tracer would.
GPU_CONST HIT_NONE = 0u;             // the ray left the scene: nothing to gather
GPU_CONST HIT_SEEN_DIRECTLY = 1u;    // the camera sees this surface (weight 1)
GPU_CONST HIT_SEEN_INDIRECTLY = 2u;  // in near mirrors, or as a compensation path's vertex
// Near mirrors followed at most this deep (two facing ones): a hit still on one after them gathers itself.
GPU_CONST MAX_MIRROR_BOUNCES = 4u;
// Glass surfaces followed at most this deep; a path still in glass after them gathers nothing. A smooth
// ball takes two (light refracted into a sphere cannot be totally reflected inside), a ball behind a pane
// four, but flat facets trap light: a clear 320-facet icosphere under a constant environment keeps 2.0 %
// of its light in paths of more than 8 segments, 1.2 % in more than 16 (path tracer, --max-depth). The
// bound also keeps a rough glass chain's shadow rays inside llvmpipe's loop budget.
GPU_CONST MAX_GLASS_BOUNCES = 16u;
struct PrimaryHit {
  SurfaceRecord surface;
  vec3 wo;      // unit, toward the camera, or the mirror (the path vertex) it is seen from
  uint valid;   // HIT_*
  vec3 weight;  // what the pixel sees of the light this surface reflects toward wo
};
GPU_SIZE(PrimaryHit, 116)

// A vertex of a compensation path: VPL light is gathered there on behalf of `pixel`, times hit.weight
// (the path's throughput, which includes the (1 - w1) factors).
struct Receiver {
  PrimaryHit hit;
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
  // Times what is added to `direct` (not to `compensation`): the direct light's pixel samples per
  // gathering sample (--direct-spp / --spp), as the resolve divides that accumulation by the former.
  float directWeight;
  // 1: the light of a caustic (... -> caster -> the primary hit, isCausticCaster) is trace_caustics':
  // a path from a non-caster whose first segment ends on a caster ends there, adding nothing.
  uint causticsApart;
  uint pad;
};
GPU_SIZE(CompensationPush, 88)

// trace_caustics.comp: the caustics (... -> caster -> primary hit) by light tracing, each invocation a
// directed particle (toward the casters' bounding sphere) and a free one (caustics.h).
struct CausticPush {
  DeviceAddress scene;
  DeviceAddress direct;        // vec4[] per pixel: the image's direct accumulation (rgb only, atomics)
  DeviceAddress layer;         // vec4[] per pixel: the caustics alone
  DeviceAddress counters;
  vec3 casterCenter;           // a sphere around every caustic caster of the scene
  float casterRadius;
  uint particleOffset;
  uint particleCount;          // of this dispatch
  uint sampleIndex;
  uint seed;
  float directScale;           // times a particle's pixel estimate into `direct`: directWeight / particles
  float layerScale;            // ... into `layer`: 1 / particles
  uint maxBounces;             // free particles' vertices at most (generate_vpls' bound)
  uint rouletteDepth;          // ... and Russian roulette from this bounce on (generate_vpls')
};
GPU_SIZE(CausticPush, 80)

// trace_primary.comp: camera rays for one pixel sample; direct light by next-event estimation.
struct TracePrimaryPush {
  DeviceAddress scene;
  DeviceAddress hits;      // PrimaryHit[pixelCount] for this sample
  DeviceAddress direct;    // vec4[] per pixel: emission + direct light, w = sample count
  DeviceAddress counters;
    uint pixelOffset;
  uint pixelCount;
  uint sampleIndex;
  uint seed;
  uint directSamples;      // light samples per hit, all dispatches together
  PixelSamples pixelSamples;  // sample sampleIndex is their point first + sampleIndex
  uint throughNearMirrors; // 1: a near mirror's pixel gathers where its reflection lands (PrimaryHit)
  // This dispatch's light samples: [directFirst, directFirst + directCount) of directSamples, in parts
  // of directPart (llvmpipe's loop budget: TRACE_PRIMARY_DIRECT_PART). The part at 0 writes the hits,
  // the emission and the sample count; the others add their light only.
  uint directFirst;
  uint directCount;
  uint directPart;
  uint pad;
};
GPU_SIZE(TracePrimaryPush, 80)
// Light samples per hit in one trace_primary dispatch: each is a shadow ray's traversal, at every
// surface of a near-mirror chain, inside llvmpipe's 65535 loop iterations per invocation.
GPU_CONST TRACE_PRIMARY_DIRECT_PART = 16u;

// generate_vpls.comp: light paths [pathOffset, pathOffset + pathCount), a VPL at every surface hit.
struct GenerateVplsPush {
  DeviceAddress scene;
  DeviceAddress lights;    // LightRecord[capacity]: the free slots of the light set's current chunk
  DeviceAddress counters;  // vplCount allocates slots
  uint pathOffset;
  uint pathCount;
  uint capacity;
  uint seed;
  uint maxBounces;         // VPLs per path at most (capacity = pathCount * maxBounces)
  uint rouletteDepth;
};
GPU_SIZE(GenerateVplsPush, 48)

// Which lights a visibility or gather pass reads: entries [entryOffset, entryOffset + entryCount) of a
// LightEntry list, or with entries = 0 the lights firstLight + e, weight 1; each light found through the
// light set's chunk table.
struct LightSelection {
  DeviceAddress chunks;   // DeviceAddress[]: the light set's chunks, LightRecord[1 << chunkShift] each
  DeviceAddress entries;  // LightEntry[], or 0
  uint firstLight;
  uint entryOffset;
  uint entryCount;
  uint chunkShift;
};
GPU_SIZE(LightSelection, 32)

// render_shadow_maps.comp: a mapSize^2 hemi-octahedral depth map per selected light, one ray per texel;
// or, with points != 0, per selected receiver point (row-column sampling's rows): entry e is then the
// hit PrimaryHit[pointIndices[e]], and the selection's chunks are not read.
struct ShadowMapPush {
  DeviceAddress scene;
  DeviceAddress depths;        // float[entryCount][mapSize^2], distance to the first hit (3.4e38: none)
  DeviceAddress counters;
  DeviceAddress points;        // PrimaryHit[], or 0: the maps are the lights'
  DeviceAddress pointIndices;  // uint[]: the hit of each entry
  LightSelection lights;       // depths[0] is the map of entry entryOffset
  uint mapSize;
  uint traverseEveryTexel;     // 1: no tile lists, every texel a ray through the BVH (tests' reference)
};
GPU_SIZE(ShadowMapPush, 80)

// gather_vpls.comp: every receiver sums the clamped contributions of the selected lights, each times its
// entry's weight.
struct GatherPush {
  DeviceAddress scene;
  DeviceAddress depths;     // maps of the entries from depthBaseEntry on (the shader reads them through
                            // set 1, ShadowMaps::set; this is their buffer, for the record)
  DeviceAddress hits;       // PrimaryHit[pixelCount], or Receiver[] with WEIGHTED_RECEIVERS
  DeviceAddress indirect;   // vec4[] per pixel: sum of clamped contributions (unnormalised flux)
  DeviceAddress removed;    // vec4[] per pixel: what clamping took away (same units); with
                            // WEIGHTED_RECEIVERS instead the compensation term's own VPL light
  DeviceAddress counters;
  LightSelection lights;
  uint pixelOffset;         // hits, indirect and removed are indexed by pixel (receivers: by receiver)
  uint pixelCount;
  uint depthBaseEntry;
  uint mapSize;
  float clampValue;         // c of min{c, f_r G}; +inf disables clamping
  uint seed;                // of the VSL integrals' directions
  // 1: a light on a caster (LIGHT_KEY_CAUSTIC) does not light a primary hit that is no caster itself:
  // trace_caustics adds that light (caustics.h).
  uint causticsApart;
  float nearRadius;         // > 0: pairs closer than this are left out (the near-field stage's: near_field.h)
};
GPU_SIZE(GatherPush, 112)

GPU_NAMESPACE_END
#endif
