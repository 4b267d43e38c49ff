// The scene as the shaders see it: BVH, triangles, vertices, materials, textures, lights, camera, and
// the surface record every method stores.
#ifndef MANYLIGHT_SCENE_TYPES_H
#define MANYLIGHT_SCENE_TYPES_H

#include "lib/shared_prelude.h"

GPU_NAMESPACE_BEGIN

// ---- scene ---------------------------------------------------------------------------------------

// BVH node as the shaders traverse it (bvh.glsl): an interior node of the binary tree holding both
// children's boxes, quantized to 8 bits per coordinate on a grid over the node's own box (the compression
// of Ylitie, Karras & Laine 2017, for a 2-wide tree), in 32 bytes: two RGBA32UI texels, which lavapipe
// fetches with vector loads (its buffer loads go a word at a time, lane by lane: a node read that way
// cost more than the rest of a traversal step). The grid step per axis is a power of two, so a corner
// decodes exactly (origin + q * step, one rounding) on the host and in GLSL alike, and the builder rounds
// every box outward: a ray that hits a child's true box hits its quantized one.
// Nodes are in depth-first order, so an interior child 0 is the next node, and one index or triangle
// suffices for both children (childWord):
//   both interior: child 1's node index;
//   one leaf: its first triangle (the interior child is the next node);
//   both leaves: child 0's first triangle (child 1's triangles follow child 0's).
struct BvhNode {
  vec3 origin;            // the grid's corner: the minimum of the node's box
  uint grid;              // bits 0-7, 8-15, 16-23: the biased float exponent of the grid step per axis;
                          // bits 24-27, 28-31: child 0's and child 1's BVH_CHILD_* kind or leaf triangle count
  uvec3 quantizedBounds;  // per axis, a byte each from the low end: child 0 min, child 0 max, child 1 min, child 1 max
  uint childWord;
};
GPU_SIZE(BvhNode, 32)

GPU_CONST BVH_CHILD_INTERIOR = 0u;     // else a leaf of that many triangles (1..8)
GPU_CONST BVH_CHILD_EMPTY_LEAF = 15u;  // no triangles: the second child of a root that is a single leaf

// The traversal's reference to a node: an interior node's index, or BVH_LEAF | count << shift | first.
GPU_CONST BVH_LEAF = 0x80000000u;
GPU_CONST BVH_LEAF_COUNT_SHIFT = 27u;  // count in bits 27-30
GPU_CONST BVH_LEAF_FIRST_MASK = 0x07ffffffu;  // first triangle in bits 0-26: scenes of < 2^27 triangles

// Möller–Trumbore wants v0 and two edges; stored in BVH order so a leaf reads contiguous memory.
struct TriangleGeometry {
  vec3 v0;
  vec3 edge1;
  vec3 edge2;
  uint flags;  // TRIANGLE_* bits; the struct is 48 bytes: three RGBA32UI texels (bvh.glsl fetches a triangle as such)
  uvec2 pad;
};
GPU_SIZE(TriangleGeometry, 48)

// The triangle's material may cut it out (alphaMode MASK or BLEND): traversal evaluates its coverage at
// each hit (alpha.glsl), so that camera rays, shadow rays, light paths and shadow maps agree on it.
GPU_CONST TRIANGLE_ALPHA_TESTED = 1u;

GPU_CONST NO_LIGHT = 0xffffffffu;

// Per-triangle shading data, in BVH order like TriangleGeometry.
struct TriangleShading {
  uvec3 vertexIndex;
  uint materialIndex;
  uint lightIndex;  // index into the light list when the triangle emits, else NO_LIGHT
};
GPU_SIZE(TriangleShading, 20)

// World-space vertex (node transforms are baked in on load). tangent.w is the bitangent sign. The last
// texel (uv1, colour) is read only by scenes that have SCENE_FEATURE_VERTEX_EXTRAS.
struct Vertex {
  vec3 position;
  vec3 normal;
  vec4 tangent;
  vec2 uv;
  vec2 uv1;           // TEXCOORD_1 (0 where a primitive has none)
  uvec2 colorHalves;  // COLOR_0 as packHalf2x16(r, g), packHalf2x16(b, a) (1 where a primitive has none)
};
GPU_SIZE(Vertex, 64)

GPU_CONST NO_TEXTURE = 0xffffffffu;
GPU_CONST MATERIAL_DOUBLE_SIDED = 1u;
// glTF alphaMode (OPAQUE sets neither): MASK cuts out where alpha < alphaCutoff; BLEND covers a point
// with probability alpha, decided by a hash of the point on its triangle (alpha.glsl), so every ray
// makes the same decision there and a pixel's samples average the coverage.
GPU_CONST MATERIAL_ALPHA_MASK = 2u;
GPU_CONST MATERIAL_ALPHA_BLEND = 4u;
// glTF transmission without KHR_materials_volume's thicknessFactor > 0: the surface is an infinitely thin
// sheet (a window pane drawn as one quad), light goes through it without bending. Else it bounds a
// volume of index `ior` and refracts.
GPU_CONST MATERIAL_THIN_WALLED = 8u;

// A caustic caster: a surface whose specular lobe is narrower than this GGX alpha along both axes
// (roughness below 0.2; brdf.glsl's isCausticCaster). Light reflected there onto what the camera sees
// (light -> caster -> primary hit) is a caustic: a camera-side path finds it only when a light sample
// happens to fall inside the caster's lobe, so the compensation paths leave it to a light tracer
// (trace_caustics.comp), whose particles reach it by sampling that lobe.
GPU_CONST_F CAUSTIC_MAX_ALPHA = 0.04;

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
  uint normalTexture;             // linear, RGB = tangent-space normal * 0.5 + 0.5
  float normalScale;              // scales the normal's tangent-plane components (glTF normalTexture.scale)
  float alphaCutoff;              // MATERIAL_ALPHA_MASK: opaque where alpha >= alphaCutoff
  // KHR_materials_transmission: the share of the dielectric base that is glass (glass.glsl), times the
  // R channel of transmissionTexture.
  float transmission;
  float ior;                      // KHR_materials_ior: the dielectric's index (1.5 by default)
  uint transmissionTexture;       // linear, R = transmission
  // KHR_materials_volume: the absorption coefficient -ln(attenuationColor) / attenuationDistance per
  // channel (per unit length, 0 without absorption) of the medium a glass surface with
  // MATERIAL_THIN_WALLED clear encloses.
  vec3 attenuation;
  uint pad;
};
GPU_SIZE(Material, 128)

// A texture as a material uses it: an RGBA8 image inside the shared texel buffer, its sampler, the
// texture coordinate set it reads, and KHR_texture_transform's affine map of those coordinates
// (uv' = (dot(transformRow0, (u, v, 1)), dot(transformRow1, (u, v, 1)))).
struct TextureInfo {
  uint texelOffset;
  uint width;
  uint height;
  uint sampling;  // TEXTURE_* below
  vec3 transformRow0;
  vec3 transformRow1;
  uvec2 pad;
};
GPU_SIZE(TextureInfo, 48)

GPU_CONST TEXTURE_WRAP_REPEAT = 0u;  // a wrap mode, per axis: bits 0-1 for u, 2-3 for v
GPU_CONST TEXTURE_WRAP_CLAMP = 1u;
GPU_CONST TEXTURE_WRAP_MIRROR = 2u;
GPU_CONST TEXTURE_WRAP_V_SHIFT = 2u;
GPU_CONST TEXTURE_NEAREST = 16u;     // else bilinear
GPU_CONST TEXTURE_TEXCOORD_1 = 32u;  // else TEXCOORD_0

GPU_CONST LIGHT_TRIANGLE = 0u;
GPU_CONST LIGHT_POINT = 1u;
GPU_CONST LIGHT_SPOT = 2u;
GPU_CONST LIGHT_DIRECTIONAL = 3u;
GPU_CONST LIGHT_ENVIRONMENT = 4u;  // SceneData.environment (one at most)

// Every light of the scene: emissive triangles, KHR_lights_punctual lights and the environment, in one list that is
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

// A pinhole camera and its film: the whole frame's pixels, and the window of them a render's image holds
// (--crop; the whole frame otherwise). Image pixel i is frame pixel windowOrigin + (i % windowSize.x,
// i / windowSize.x), and its rays and random streams are that frame pixel's (film.glsl), so windows of
// one frame tile its image exactly.
struct Camera {
  vec3 position;
  float tanHalfFovY;
  vec3 forward;
  float aspect;       // of the whole frame
  vec3 right;
  float pad0;
  vec3 up;
  float pad1;
  uvec2 frameSize;
  uvec2 windowOrigin;
  uvec2 windowSize;
  uvec2 pad2;
};
GPU_SIZE(Camera, 96)

// The scene as the shaders see it. The BVH's nodes and triangles, the triangles' shading, the vertices,
// materials and lights are read as texels, through GpuScene::sceneTexels (bvh.glsl, scene_texels.glsl);
// the textures, read in textured scenes only, through these buffer references.
// The environment light (scene/environment.h says its convention): an equirectangular map of
// piecewise-constant texels, drawn by luminance x sin(theta) through a cdf of rows and one of columns
// per row.
struct EnvironmentMap {
  DeviceAddress texels;     // vec4[width * height]: rgb radiance, a the texel's probability
  DeviceAddress rowCdf;     // float[height], inclusive
  DeviceAddress columnCdf;  // float[width * height], each row's inclusive
  uint width;
  uint height;
  float rotationCos;        // of the angle the environment is turned by about +Y
  float rotationSin;
};
GPU_SIZE(EnvironmentMap, 40)

struct SceneData {
  DeviceAddress textures;    // TextureInfo[]
  DeviceAddress texels;      // uint[] (RGBA8)
  DeviceAddress environment;  // EnvironmentMap, or 0 for none
  Camera camera;
  vec3 boundsMin;
  uint lightCount;
  vec3 boundsMax;
  uint triangleCount;
  // The scene's size: the largest extent of its bounds, rounded up to a power of two (so scaling a
  // scene by a power of two scales it exactly). Every length tolerance of the shaders (ray offsets near
  // the origin, coincidence tests) is relative to it, so an image does not change with the scene's units.
  float scale;
  uint environmentLight;  // its index in the light list, or NO_LIGHT
  // The emitter tree over the finite lights, which come first in the light list (emitter_tree_types.h),
  // and each light's trail in it; both 0 without finite lights.
  DeviceAddress emitterTree;    // EmitterTreeNode[]
  DeviceAddress emitterTrails;  // uvec2 per light
  // The finite lights' summed selection probability, which is the cdf at the last of them: a light drawn
  // through the tree is drawn with this probability times the walk's.
  float finiteLightShare;
  uint pad;
};
GPU_SIZE(SceneData, 24 + 96 + 32 + 8 + 24)

// Specialization constant ids: feature variants a scene may not call for, so the pipeline is compiled
// without them (less JIT time on lavapipe, no dead branches).
// SPEC_SCENE_FEATURES holds SCENE_FEATURE_* bits: the features some triangle of the scene uses (host:
// sceneFeatureBits, from the scene's analysis). A shader compiles out the code of every feature whose bit
// is clear; the default, SCENE_FEATURES_ALL, is the general pipeline.
GPU_CONST SPEC_SCENE_FEATURES = 0u;
GPU_CONST SCENE_FEATURE_BASE_COLOR_TEXTURE = 1u;
GPU_CONST SCENE_FEATURE_METALLIC_ROUGHNESS_TEXTURE = 2u;
GPU_CONST SCENE_FEATURE_EMISSIVE_TEXTURE = 4u;
GPU_CONST SCENE_FEATURE_SPECULAR_TEXTURE = 8u;
GPU_CONST SCENE_FEATURE_SPECULAR_COLOR_TEXTURE = 16u;
GPU_CONST SCENE_FEATURE_ANISOTROPY_TEXTURE = 32u;
GPU_CONST SCENE_FEATURE_ANISOTROPY = 64u;       // some anisotropyStrength > 0
GPU_CONST SCENE_FEATURE_SPECULAR_LOBE = 128u;   // some metallic > 0 or specularFactor > 0 (else pure Lambert)
GPU_CONST SCENE_FEATURE_TRIANGLE_LIGHTS = 256u;
GPU_CONST SCENE_FEATURE_POINT_LIGHTS = 512u;
GPU_CONST SCENE_FEATURE_SPOT_LIGHTS = 1024u;
GPU_CONST SCENE_FEATURE_DIRECTIONAL_LIGHTS = 2048u;
GPU_CONST SCENE_FEATURE_PUNCTUAL_LIGHTS = 512u | 1024u | 2048u;
GPU_CONST SCENE_FEATURE_ENVIRONMENT = 4096u;
GPU_CONST SCENE_FEATURE_NORMAL_TEXTURE = 8192u;
GPU_CONST SCENE_FEATURE_ALPHA = 16384u;         // some triangle is TRIANGLE_ALPHA_TESTED
GPU_CONST SCENE_FEATURE_VERTEX_EXTRAS = 32768u; // some primitive has TEXCOORD_1 or COLOR_0
GPU_CONST SCENE_FEATURE_TRANSMISSION_TEXTURE = 65536u;
GPU_CONST SCENE_FEATURE_TRANSMISSION = 131072u; // some transmission > 0: glass (glass.glsl)
GPU_CONST SCENE_FEATURE_IOR = 262144u;          // some KHR_materials_ior index other than 1.5
GPU_CONST SCENE_FEATURES_ALL = 524287u;
// Ids from SPEC_METHOD_FIRST on belong to each method's passes (vpl_types.h).
GPU_CONST SPEC_METHOD_FIRST = 1u;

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

GPU_NAMESPACE_END
#endif
