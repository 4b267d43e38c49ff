// The one definition of every struct that crosses the host/shader boundary.
// Included by C++ (namespace gpu, glm types) and by GLSL (scalar block layout), so a layout is never written
// twice. Rules: only 4- and 8-byte scalars, vec2/3/4 of floats, uvec of uints; 8-byte members first or at
// 8-byte offsets. Every struct's size is asserted on the C++ side.
#ifndef MANYLIGHT_SHARED_TYPES_H
#define MANYLIGHT_SHARED_TYPES_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace gpu {
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using uvec2 = glm::uvec2;
using uvec3 = glm::uvec3;
using uint = uint32_t;
using DeviceAddress = uint64_t;
#define GPU_CONST static constexpr uint32_t
#define GPU_CONST_F static constexpr float
#define GPU_SIZE(type, bytes) static_assert(sizeof(type) == (bytes), #type " layout changed: update shaders");
#else
#define DeviceAddress uint64_t
#define GPU_CONST const uint
#define GPU_CONST_F const float
#define GPU_SIZE(type, bytes)
#endif

// ---- scene ---------------------------------------------------------------------------------------

// Flattened BVH node. Interior: children at leftOrFirst and leftOrFirst + 1. Leaf: triangleCount > 0
// triangles starting at leftOrFirst (in BVH order).
struct BvhNode {
  vec3 boundsMin;
  uint leftOrFirst;
  vec3 boundsMax;
  uint triangleCount;
};
GPU_SIZE(BvhNode, 32)

// Möller–Trumbore wants v0 and two edges; stored in BVH order so a leaf reads contiguous memory.
struct TriangleGeometry {
  vec3 v0;
  vec3 edge1;
  vec3 edge2;
};
GPU_SIZE(TriangleGeometry, 36)

GPU_CONST NO_LIGHT = 0xffffffffu;

// Per-triangle shading data, in BVH order like TriangleGeometry.
struct TriangleShading {
  uvec3 vertexIndex;
  uint materialIndex;
  uint lightIndex;  // index into the light list when the triangle emits, else NO_LIGHT
};
GPU_SIZE(TriangleShading, 20)

// World-space vertex (node transforms are baked in on load). tangent.w is the bitangent sign.
struct Vertex {
  vec3 position;
  vec3 normal;
  vec4 tangent;
  vec2 uv;
};
GPU_SIZE(Vertex, 48)

GPU_CONST NO_TEXTURE = 0xffffffffu;
GPU_CONST MATERIAL_DOUBLE_SIDED = 1u;

// glTF pbrMetallicRoughness + KHR_materials_emissive_strength/specular/anisotropy. Texture fields index
// the TextureInfo list or are NO_TEXTURE.
struct Material {
  vec4 baseColorFactor;
  vec3 emission;  // emissiveFactor * emissiveStrength: radiance
  float metallic;
  vec3 specularColor;
  float roughness;
  float specularFactor;
  float anisotropyStrength;
  float anisotropyRotation;  // radians, counter-clockwise from the tangent
  uint flags;
  uint baseColorTexture;          // sRGB, RGBA
  uint metallicRoughnessTexture;  // linear, G = roughness, B = metallic
  uint emissiveTexture;           // sRGB
  uint specularTexture;           // linear, A = specular
  uint specularColorTexture;      // sRGB
  uint anisotropyTexture;         // linear, RG = direction, B = strength
  uint pad0;
  uint pad1;
};
GPU_SIZE(Material, 96)

// An RGBA8 image inside the shared texel buffer (one uint per texel), sampled bilinearly with repeat.
struct TextureInfo {
  uint texelOffset;
  uint width;
  uint height;
  uint pad;
};
GPU_SIZE(TextureInfo, 16)

GPU_CONST LIGHT_TRIANGLE = 0u;
GPU_CONST LIGHT_POINT = 1u;
GPU_CONST LIGHT_SPOT = 2u;
GPU_CONST LIGHT_DIRECTIONAL = 3u;

// Every light of the scene: emissive triangles and KHR_lights_punctual lights, in one list that is
// sampled in proportion to (estimated) power through the cumulative distribution `cdf`.
struct Light {
  vec3 position;    // point/spot position
  uint type;
  vec3 direction;   // spot/directional: the direction light travels
  uint triangle;    // LIGHT_TRIANGLE: triangle index (BVH order)
  vec3 intensity;   // point/spot: radiant intensity; directional: irradiance
  float probability;  // selection probability
  float cdf;          // inclusive cumulative probability
  float area;         // LIGHT_TRIANGLE: world-space area
  float cosOuter;     // spot cone: cos(outerConeAngle)
  float cosInner;     // spot cone: cos(innerConeAngle)
};
GPU_SIZE(Light, 64)

struct Camera {
  vec3 position;
  float tanHalfFovY;
  vec3 forward;
  float aspect;
  vec3 right;
  float pad0;
  vec3 up;
  float pad1;
};
GPU_SIZE(Camera, 64)

// The scene as the shaders see it: device addresses of every array, read through buffer references.
struct SceneData {
  DeviceAddress nodes;       // BvhNode[]
  DeviceAddress triangles;   // TriangleGeometry[]
  DeviceAddress shading;     // TriangleShading[]
  DeviceAddress vertices;    // Vertex[]
  DeviceAddress materials;   // Material[]
  DeviceAddress textures;    // TextureInfo[]
  DeviceAddress texels;      // uint[] (RGBA8)
  DeviceAddress lights;      // Light[]
  Camera camera;
  vec3 boundsMin;
  uint lightCount;
  vec3 boundsMax;
  uint triangleCount;
  // The scene's size: the largest extent of its bounds, rounded up to a power of two (so scaling a
  // scene by a power of two scales it exactly). Every length tolerance of the shaders (ray offsets near
  // the origin, coincidence tests) is relative to it, so an image does not change with the scene's units.
  float scale;
  uint pad0;
};
GPU_SIZE(SceneData, 64 + 64 + 32 + 8)

// Specialization constant ids: feature variants a scene may not call for, so the pipeline is compiled
// without them (less JIT time on lavapipe, no dead branches).
GPU_CONST SPEC_SCENE_HAS_TEXTURES = 0u;
GPU_CONST SPEC_VISIBILITY_MODE = 1u;       // gather_vpls: VISIBILITY_*
GPU_CONST SPEC_VPL_EMISSION_DIFFUSE = 2u;  // gather_vpls: VPLs emit through their diffuse lobe only

GPU_CONST SPEC_WEIGHTED_RECEIVERS = 3u;    // gather_vpls: receivers are compensation-path vertices

GPU_CONST VISIBILITY_SHADOW_MAP = 0u;
GPU_CONST VISIBILITY_RAY = 1u;
GPU_CONST VISIBILITY_COMPARE = 2u;  // shadow maps for the image, shadow rays to count disagreements
GPU_CONST VISIBILITY_HYBRID = 3u;   // shadow maps, and a shadow ray where the map's 2x2 footprint disagrees

// ---- passes --------------------------------------------------------------------------------------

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

// trace_paths.comp: one path per pixel of [pixelOffset, pixelOffset + pixelCount) for sample `sampleIndex`.
struct PathTracePush {
  DeviceAddress scene;         // SceneData
  DeviceAddress accumulation;  // vec4[] per pixel: rgb sum of finite samples, w = their count
  DeviceAddress counters;      // RenderCounters
  uvec2 imageSize;
  uint pixelOffset;
  uint pixelCount;
  uint sampleIndex;
  uint seed;
  uint maxDepth;       // 0 = unlimited (Russian roulette ends paths)
  uint rouletteDepth;  // bounces before Russian roulette starts
};
GPU_SIZE(PathTracePush, 56)

// resolve_image.comp: (accumulation + secondary * secondaryScale) / count -> linear RGBA float image.
struct ResolvePush {
  DeviceAddress accumulation;  // vec4[]: rgb sum, w = sample count
  DeviceAddress secondary;     // vec4[] added after scaling (VPL light, unnormalised), or 0 for none
  DeviceAddress image;         // vec4[]
  uint pixelCount;
  float secondaryScale;
};
GPU_SIZE(ResolvePush, 32)

// A surface point with its evaluated material: what a VPL and a primary hit both carry.
struct SurfaceRecord {
  vec3 position;
  vec3 geometricNormal;  // unit, on the side that is lit (VPL) or seen (primary hit)
  vec3 normal;           // shading frame
  vec3 tangent;
  vec3 baseColor;
  float metallic;
  vec2 alpha;
  float specular;
  vec3 specularColor;
};
GPU_SIZE(SurfaceRecord, 88)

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
  uint rayCount;
  uint mode;              // RAY_MODE_* bits
  uint repeat;            // trace each ray this many times (benchmark)
  uint pad;
};
GPU_SIZE(TraceRaysPush, 40)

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
};
GPU_SIZE(BrdfProbeInput, 48)

struct BrdfProbeOutput {
  vec3 albedoSampled;    // E[f cos / pdf] over BRDF samples (a lost sample counts as 0)
  float pdfIntegral;     // ∫ pdf dω, by uniform sphere sampling
  vec3 albedoUniform;    // ∫ f cos dω, by uniform hemisphere sampling (independent of the sampler)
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

#ifdef __cplusplus
}  // namespace gpu
#endif
#endif
