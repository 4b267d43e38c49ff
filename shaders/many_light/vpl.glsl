// Virtual point lights: where light paths start, how a VPL's hemisphere maps onto its shadow map, and
// the shadow-map lookup.
#ifndef VPL_GLSL
#define VPL_GLSL
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "lib/lights.glsl"
#include "many_light/vpl_types.h"
#include "lib/packing.glsl"
#include "lib/random.glsl"
#include "many_light/vsl.glsl"

layout(buffer_reference, scalar) buffer LightRecords { LightRecord v[]; };
layout(buffer_reference, scalar) readonly buffer LightChunks { uint64_t v[]; };
layout(buffer_reference, scalar) readonly buffer LightEntries { LightEntry v[]; };
layout(buffer_reference, scalar) buffer PrimaryHits { PrimaryHit v[]; };

// ---- the light set -------------------------------------------------------------------------------

// A virtual point light as the passes use it, unpacked from its LightRecord.
struct Vpl {
  SurfaceRecord surface;
  vec3 incident;  // unit, from the VPL toward where its light came from
  vec3 flux;
  float radius;   // its sphere's, for virtual spherical lights (0 until the light set assigns them)
  uint key;       // its light path and bounce (LightRecord.key)
};

// Spheres are never smaller than this fraction of the scene's scale: below it a sphere is a point for
// float arithmetic, and 1 / (pi r^2) would overflow.
const float VSL_MIN_RADIUS = 1e-6;

const float HALF_MAX = 65504.0;

LightRecord packLight(Surface s, vec3 incident, vec3 flux, uint key) {
  BrdfParams m = s.brdf;
  m.specularColor = min(m.specularColor, vec3(HALF_MAX));  // glTF bounds it below only; a half would be inf
  return LightRecord(s.position, s.normal, flux, packDirection(s.geometricNormal), packDirection(s.tangent),
                     packDirection(incident), packUnorm2x16(m.baseColor.rg),
                     packUnorm2x16(vec2(m.baseColor.b, m.metallic)), packHalf2x16(m.specularColor.rg),
                     packHalf2x16(vec2(m.specularColor.b, m.specular)), packHalf2x16(m.alpha), 0.0, key);
}

Vpl unpackLight(LightRecord r) {
  vec2 baseB = unpackUnorm2x16(r.baseColorBMetallic), specularB = unpackHalf2x16(r.specularColorBSpecular);
  // The decoded tangent is made orthogonal to the (exact) normal again: the frame's bitangent is their cross.
  vec3 tangent = unpackDirection(r.tangent);
  tangent = normalize(tangent - r.normal * dot(r.normal, tangent));
  SurfaceRecord s = SurfaceRecord(r.position, unpackDirection(r.geometricNormal), r.normal, tangent,
                                  vec3(unpackUnorm2x16(r.baseColorRG), baseB.x), baseB.y,
                                  unpackHalf2x16(r.alpha), specularB.y,
                                  vec3(unpackHalf2x16(r.specularColorRG), specularB.x));
  return Vpl(s, unpackDirection(r.incident), r.flux, r.radius, r.key);
}

// Entry e of a selection: from its list, or the contiguous range's light firstLight + e, weight 1.
// (Not a ?: of the two: glslang then stores the buffer's struct type into the function's, invalid SPIR-V.)
LightEntry selectedEntry(LightSelection selection, uint e) {
  if (selection.entries == 0ul) return LightEntry(selection.firstLight + e, 1.0);
  LightEntry entry = LightEntries(selection.entries).v[e];
  return entry;
}

LightRecord loadLightRecord(LightSelection selection, uint light) {
  uint64_t chunk = LightChunks(selection.chunks).v[light >> selection.chunkShift];
  return LightRecords(chunk).v[light & ((1u << selection.chunkShift) - 1u)];
}

Vpl loadLight(LightSelection selection, uint light) { return unpackLight(loadLightRecord(selection, light)); }

// `hits[index]` for a subgroup that reads the same hit together (row-column sampling's rows: every light
// against one row point), loaded by one invocation as loadEntryLightForSubgroup does.
PrimaryHit loadHitForSubgroup(uint64_t hits, uint index) {
  PrimaryHit x;
  if (subgroupElect()) x = PrimaryHits(hits).v[index];
  SurfaceRecord s = x.surface;
  s = SurfaceRecord(subgroupBroadcastFirst(s.position), subgroupBroadcastFirst(s.geometricNormal),
                    subgroupBroadcastFirst(s.normal), subgroupBroadcastFirst(s.tangent),
                    subgroupBroadcastFirst(s.baseColor), subgroupBroadcastFirst(s.metallic),
                    subgroupBroadcastFirst(s.alpha), subgroupBroadcastFirst(s.specular),
                    subgroupBroadcastFirst(s.specularColor));
  return PrimaryHit(s, subgroupBroadcastFirst(x.wo), subgroupBroadcastFirst(x.valid), subgroupBroadcastFirst(x.weight));
}

// Caustics apart (caustics.h): which pixel hits leave the lights on casters (LIGHT_KEY_CAUSTIC) out of
// their gather. A surface the camera sees that casts none: trace_caustics splats that light (into what
// the camera sees directly). A surface seen in near mirrors: a caster's lobe seen in a mirror is the
// glossy VPLs' spike at its worst (a mirror VPL's lobe through another mirror, weighted by a cluster in
// row-column sampling: single pixels at 200 times their value); its compensation path carries that light
// instead (trace_compensation's carriesCasterLight), and without compensation it is clamped away.
bool leavesCausticsOut(PrimaryHit x) {
  return x.valid == HIT_SEEN_INDIRECTLY || (x.valid == HIT_SEEN_DIRECTLY && !isCausticCaster(fromRecord(x.surface).brdf));
}

// Entry e's light, its flux times the entry's weight, for a subgroup that reads the same entry together
// (the gather: every invocation walks the whole selection; call from uniform control flow). One
// invocation loads it and the others take it by broadcast: lavapipe loads a buffer a word at a time
// for every active invocation, so a record loaded by all eight costs eight times one loaded by one.
Vpl loadEntryLightForSubgroup(LightSelection selection, uint e) {
  LightRecord r;
  float weight;
  if (subgroupElect()) {
    LightEntry entry = selectedEntry(selection, e);
    r = loadLightRecord(selection, entry.light);
    weight = entry.weight;
  }
  r = LightRecord(subgroupBroadcastFirst(r.position), subgroupBroadcastFirst(r.normal), subgroupBroadcastFirst(r.flux),
                  subgroupBroadcastFirst(r.geometricNormal), subgroupBroadcastFirst(r.tangent),
                  subgroupBroadcastFirst(r.incident), subgroupBroadcastFirst(r.baseColorRG),
                  subgroupBroadcastFirst(r.baseColorBMetallic), subgroupBroadcastFirst(r.specularColorRG),
                  subgroupBroadcastFirst(r.specularColorBSpecular), subgroupBroadcastFirst(r.alpha),
                  subgroupBroadcastFirst(r.radius), subgroupBroadcastFirst(r.key));
  Vpl vpl = unpackLight(r);
  vpl.flux *= subgroupBroadcastFirst(weight);
  return vpl;
}

// ---- light emission: the first segment of a light path ------------------------------------------

struct EmittedRay {
  vec3 origin;
  vec3 direction;
  vec3 flux;   // Le cos / (pdf_position pdf_direction) / p_select: the power this path carries
  bool valid;
};

vec3 sampleUniformCone(float cosMax, vec2 u) {
  float cosTheta = 1.0 - u.x * (1.0 - cosMax);
  float sinTheta = sqrt(max(0.0, 1.0 - cosTheta * cosTheta));
  float phi = 2.0 * PI * u.y;
  return vec3(sinTheta * cos(phi), sinTheta * sin(phi), cosTheta);
}

vec3 frameToWorld(vec3 n, vec3 local) {
  vec3 t, b;
  basisFromNormal(n, t, b);
  return local.x * t + local.y * b + local.z * n;
}

EmittedRay emitFromTriangle(SceneData scene, Light light, vec4 u) {
  TriangleGeometry tri = fetchTriangle(light.triangle);
  TriangleShading shading = fetchShading(light.triangle);
  Material material = fetchMaterial(shading.materialIndex);
  float su = sqrt(u.x);
  vec2 bary = vec2(1.0 - su, u.y * su);
  vec3 n = normalize(cross(tri.edge1, tri.edge2));
  bool doubleSided = (material.flags & MATERIAL_DOUBLE_SIDED) != 0u;
  float sidePdf = 1.0;
  if (doubleSided) {  // either face, with probability 1/2 each
    sidePdf = 0.5;
    if (u.z < 0.5) n = -n;
    u.z = fract(u.z * 2.0);  // reuse the choice's random number, rescaled
  }
  vec3 local = sampleCosineHemisphere(vec2(u.z, u.w));
  EmittedRay ray;
  ray.direction = frameToWorld(n, local);
  ray.origin = offsetRayOrigin(scene, tri.v0 + bary.x * tri.edge1 + bary.y * tri.edge2, n);
  vec3 Le = emittedRadiance(scene, material, interpolateUv(scene, shading.vertexIndex, bary), true);
  // Le cos / ((1 / A) (cos / pi) sidePdf p_select)
  ray.flux = Le * (PI * light.area / (sidePdf * light.probability));
  ray.valid = local.z > 0.0;
  return ray;
}

EmittedRay emitFromPunctual(SceneData scene, Light light, vec4 u) {
  EmittedRay ray;
  ray.valid = true;
  if (isLightType(light, LIGHT_DIRECTIONAL, SCENE_FEATURE_DIRECTIONAL_LIGHTS)) {
    // A disk as wide as the scene's bounding sphere, facing the light, behind the scene.
    vec3 center = 0.5 * (scene.boundsMin + scene.boundsMax);
    float radius = 0.5 * length(scene.boundsMax - scene.boundsMin) * 1.001;
    vec2 disk = sqrt(u.x) * vec2(cos(2.0 * PI * u.y), sin(2.0 * PI * u.y)) * radius;
    ray.direction = light.direction;
    ray.origin = center - light.direction * (2.0 * radius) + frameToWorld(light.direction, vec3(disk, 0.0));
    ray.flux = light.intensity * (PI * radius * radius / light.probability);
    return ray;
  }
  ray.origin = light.position;
  if (isLightType(light, LIGHT_SPOT, SCENE_FEATURE_SPOT_LIGHTS)) {  // uniform inside the outer cone
    ray.direction = frameToWorld(light.direction, sampleUniformCone(light.cosOuter, u.xy));
    float pdf = 1.0 / (2.0 * PI * (1.0 - light.cosOuter));
    ray.flux = light.intensity * (spotAttenuation(light, -ray.direction) / (pdf * light.probability));
  } else {
    float z = 1.0 - 2.0 * u.x;
    float r = sqrt(max(0.0, 1.0 - z * z));
    ray.direction = vec3(r * cos(2.0 * PI * u.y), r * sin(2.0 * PI * u.y), z);
    ray.flux = light.intensity * (4.0 * PI / light.probability);
  }
  return ray;
}

EmittedRay emitFromLight(SceneData scene, inout Rng rng) {
  Light light = fetchLight(selectLight(scene, rngNext(rng)));
  vec4 u = vec4(rngNext2(rng), rngNext2(rng));
  return isTriangleLight(light) ? emitFromTriangle(scene, light, u) : emitFromPunctual(scene, light, u);
}

// ---- shadow maps ---------------------------------------------------------------------------------
// Each VPL's depth map covers the hemisphere around its shading normal, in the hemi-octahedral
// parametrisation: the hemisphere projected onto the octahedron |x| + |y| + z = 1, whose upper half is a
// diamond, turned 45 degrees to fill the square [-1, 1]^2. Texels are close to equal solid angle (within
// a factor ~2), with no seam and no wasted texel, unlike a paraboloid map's corners.

vec2 hemiOctEncode(vec3 d) {  // d.z >= 0
  vec2 p = d.xy / (abs(d.x) + abs(d.y) + d.z);
  return vec2(p.x + p.y, p.x - p.y);
}

vec3 hemiOctDecode(vec2 e) {
  vec2 p = 0.5 * vec2(e.x + e.y, e.x - e.y);
  return normalize(vec3(p, 1.0 - abs(p.x) - abs(p.y)));
}

// The frame of a VPL's shadow map (tangents need only be consistent between render and lookup).
void shadowFrame(vec3 n, out vec3 t, out vec3 b) { basisFromNormal(n, t, b); }

// Where shadow rays of a VPL start: off its surface on the lit side.
vec3 vplRayOrigin(SceneData scene, SurfaceRecord s) { return offsetRayOrigin(scene, s.position, s.geometricNormal); }

const float NO_OCCLUDER = 3.4e38;

// Shadow-map lookups. A texel's depth is the distance to the first hit along its centre direction, while
// the receiver lies along a direction somewhere inside a 2x2 neighbourhood of texels, so "is the receiver
// nearer than the depth" needs a reference depth for each texel.
//
// The first version compared every texel with the receiver's distance plus a bias wide enough for
// grazing receivers, whose depth changes fast across a texel (0.5 % + half a texel's angle: 4.4 % of the
// distance at 32^2), after moving the receiver half a texel's footprint off its surface.
//
// Now each texel's reference is where its own centre direction crosses the receiver's tangent plane
// (receiver-plane depth, as Isidoro 2006 does for rasterised maps): a planar receiver's own surface, seen
// by a neighbouring texel, then lies exactly at the reference at any slope, so no slope bias is needed.
// The plane is moved toward the VPL by a margin along the receiver's normal, a quarter of a texel's
// footprint (enough for the sag of a curved receiver between texel centres and for rounding), and at
// most half the plane's distance (a VPL on the receiver's own plane). Texels whose direction does not
// cross the plane in front compare with the receiver's distance. Measured against shadow rays this
// disagrees less than the first version on the Cornell box and leaks less into a closed box (README).
//
// What no per-texel reference can fix: an occluder nearer to the receiver than the margin, and a texel
// ray that passes beside an occluder the receiver's own direction grazes (the outline of an object seen
// from the VPL). Those show as texels that disagree; VISIBILITY_HYBRID traces a ray for exactly those.
// The texel's angle is about sqrt(2 pi) / mapSize on the hemi-octahedral map.
float shadowTexelAngle(uint mapSize) { return 2.5 / float(mapSize); }

const float SHADOW_PLANE_MARGIN = 0.25;  // of a texel's footprint at the receiver's distance

struct ShadowReceiver {
  vec3 direction;       // unit, from the VPL's ray origin toward the receiver (map frame)
  vec3 normal;          // the receiver's geometric normal, facing the VPL (map frame)
  float planeDistance;  // the moved tangent plane's distance from the VPL's ray origin
  float dist;           // the receiver's distance
};

ShadowReceiver shadowReceiver(vec3 receiverLocal, vec3 normalLocal, uint mapSize) {
  ShadowReceiver r;
  r.dist = length(receiverLocal);
  r.direction = receiverLocal / r.dist;
  r.normal = normalLocal;
  float h = max(-dot(normalLocal, receiverLocal), 0.0);
  r.planeDistance = h - min(r.dist * shadowTexelAngle(mapSize) * SHADOW_PLANE_MARGIN, 0.5 * h);
  return r;
}

float referenceDepth(ShadowReceiver r, vec3 texelDirection) {
  float approach = -dot(r.normal, texelDirection);
  return approach > 0.0 ? min(r.planeDistance / approach, NO_OCCLUDER) : r.dist;
}

// Float rounding alone separates a surface from itself: the relative tolerance of a depth comparison.
const float SHADOW_DEPTH_TOLERANCE = 1e-3;

// A batch of shadow maps' depths (ShadowMaps::set; render_shadow_maps writes them through their address):
// read as texels, which lavapipe fetches with vector loads, not a word at a time for every lane.
layout(set = 1, binding = 0) uniform samplerBuffer shadowDepths;

float texelVisibility(uint base, uint mapSize, ivec2 texel, ShadowReceiver r) {
  ivec2 t = clamp(texel, ivec2(0), ivec2(mapSize - 1u));
  vec3 direction = hemiOctDecode((vec2(t) + 0.5) / float(mapSize) * 2.0 - 1.0);
  float reference = referenceDepth(r, direction) * (1.0 - SHADOW_DEPTH_TOLERANCE);
  return texelFetch(shadowDepths, int(base + uint(t.y) * mapSize + uint(t.x))).x >= reference ? 1.0 : 0.0;
}

// Fraction of the 2x2 neighbourhood (bilinear weights) that sees the receiver. receiverLocal and
// normalLocal are in the map's frame (z = the VPL's normal), relative to the VPL's ray origin.
// Written out, not looped: see the loop budget note in README.md.
float shadowMapVisibility(uint base, uint mapSize, vec3 receiverLocal, vec3 normalLocal) {
  countFlops(FLOPS_SHADOW_LOOKUP);
  ShadowReceiver r = shadowReceiver(receiverLocal, normalLocal, mapSize);
  if (r.direction.z <= 0.0) return 0.0;
  vec2 p = (hemiOctEncode(r.direction) * 0.5 + 0.5) * float(mapSize) - 0.5;
  vec2 cell = floor(p);
  vec2 f = p - cell;
  ivec2 i = ivec2(cell);
  float v00 = texelVisibility(base, mapSize, i, r);
  float v10 = texelVisibility(base, mapSize, i + ivec2(1, 0), r);
  float v01 = texelVisibility(base, mapSize, i + ivec2(0, 1), r);
  float v11 = texelVisibility(base, mapSize, i + ivec2(1, 1), r);
  return mix(mix(v00, v10, f.x), mix(v01, v11, f.x), f.y);
}
// ---- a (receiver, VPL) pair: what every gather computes --------------------------------------------

// What a receiver needs for every VPL, computed once.
struct VplReceiver {
  Surface surface;
  vec3 woLocal;      // toward the camera (or the previous path vertex), in the shading frame
  vec3 rayOrigin;    // where its shadow rays start
  float coincident2; // squared distance below which a VPL is taken as coincident
};

VplReceiver vplReceiver(SceneData scene, PrimaryHit x) {
  VplReceiver r;
  r.surface = fromRecord(x.surface);
  r.woLocal = toLocal(r.surface, x.wo);
  r.rayOrigin = offsetRayOrigin(scene, x.surface.position, x.surface.geometricNormal);
  r.coincident2 = scene.scale * scene.scale * 1e-12;
  return r;
}

// The VPL's emission toward x: its BRDF from the incident direction (diffuse lobe only on request).
vec3 vplEmission(Vpl vpl, vec3 toX, bool diffuseOnly) {
  Surface p = fromRecord(vpl.surface);
  vec3 wi = toLocal(p, vpl.incident), wo = toLocal(p, toX);
  // The "common solution" of the seed keeps only the Lambertian part, and loses the glossy light.
  return diffuseOnly ? evalDiffuseLobe(p.brdf, wi, wo) : evalBrdf(p.brdf, wi, wo);
}

// A (receiver, light) pair: the light's unclamped, unoccluded contribution, and the receiver factor that
// clamping bounds (w1 = min{1, c / receiverPeak}). Point lights: full = emitted * fxG, emitted = Phi f_r at
// the VPL, fxG = f_r G at the receiver. Spherical lights: the cone integrals of vsl.glsl, whose receiver
// integral tends to f_r G as the radius goes to 0. Not valid: no contribution at all.
struct LightPair {
  vec3 full;
  float receiverPeak;  // max_rgb of the receiver factor
  vec3 vplOrigin;      // the VPL's ray origin (vplRayOrigin), where its map's rays start
  bool valid;
  uint nonFinite;      // VSL integrand samples left out as non-finite
};

// How each light of a pass is modelled (the gathers' specialization constants).
struct LightModel {
  bool diffuseEmission;  // emit through the diffuse lobe only
  bool spherical;        // virtual spherical lights, of each light's radius
  uint vslSamples;       // VSL directions per sampling strategy
};

// Per-pair seed of the VSL integral's lattice shift: independent across pixels and lights. A light is
// known by its key (its path and bounce), not its slot or position: the image is the same from run to
// run, and moving or scaling the scene changes no random number.
uint vslPairSeed(uint receiverKey, Vpl light, uint seed) {
  return pcgHash(receiverKey ^ pcgHash(light.key ^ pcgHash(seed + 0x68e31da4u)));
}

LightPair lightPair(SceneData scene, Vpl vpl, PrimaryHit x, VplReceiver receiver, LightModel model, uint pairSeed) {
  LightPair pair;
  pair.valid = false;
  pair.nonFinite = 0u;
  vec3 d = x.surface.position - vpl.surface.position;
  float dist2 = dot(d, d);
  if (!(dist2 > receiver.coincident2)) return pair;  // coincident: a measure-zero event, and G would be infinite
  countFlops(FLOPS_PAIR_GEOMETRY);
  float dist = sqrt(dist2);
  vec3 toX = d / dist;
  float cosP = dot(vpl.surface.normal, toX), cosX = -dot(x.surface.normal, toX);
  // Which side of each surface the other end lies on is decided between the offset ends, as the shadow
  // ray sees them: the two faces of a zero-thickness wall are then never lit through each other
  // (between the unmoved points, rounding puts either face a few ulps in front of the other). A sphere
  // takes its visibility at its centre (the paper's assumption), so the same test holds for it.
  pair.vplOrigin = vplRayOrigin(scene, vpl.surface);
  vec3 between = receiver.rayOrigin - pair.vplOrigin;
  if (dot(vpl.surface.geometricNormal, between) <= 0.0 || dot(x.surface.geometricNormal, between) >= 0.0)
    return pair;
  if (model.spherical) {
    // Part of a sphere may rise above either horizon while its centre lies below it: no cosine test here,
    // the integrand's cosines decide.
    Surface p = fromRecord(vpl.surface);
    VslEnd receiverEnd = VslEnd(receiver.surface, receiver.woLocal, false);
    VslEnd lightEnd = VslEnd(p, toLocal(p, vpl.incident), model.diffuseEmission);
    float radius = max(vpl.radius, scene.scale * VSL_MIN_RADIUS);
    VslIntegral integral = vslIntegral(receiverEnd, lightEnd, radius, model.vslSamples, pairSeed);
    pair.full = vpl.flux * integral.emitted;
    pair.receiverPeak = maxComponent(integral.receiver);
    pair.nonFinite = integral.nonFinite;
  } else {
    if (cosP <= 0.0 || cosX <= 0.0) return pair;
    countFlops(FLOPS_PAIR_POINT);
    Surface sx = receiver.surface;
    vec3 fxG = evalBrdf(sx.brdf, receiver.woLocal, toLocal(sx, -toX)) * (cosP * cosX / dist2);
    vec3 emitted = vpl.flux * vplEmission(vpl, toX, model.diffuseEmission);
    // A NaN f_r G is no contribution; a NaN emission goes on, to be counted as non-finite.
    if (!(maxComponent(fxG) > 0.0) || maxComponent(emitted) <= 0.0) return pair;
    pair.full = emitted * fxG;
    pair.receiverPeak = maxComponent(fxG);
    pair.valid = true;
    return pair;
  }
  pair.valid = pair.receiverPeak > 0.0 && !(maxComponent(pair.full) <= 0.0);
  return pair;
}

// Row-column sampling's near field (near_field.h): a pair closer than r whose receiver factor f_r G
// exceeds 1 / (pi r^2), what a white Lambertian receiver facing a light at distance r would get, is
// gathered exactly (gather_near); the rows and the columns leave it out. r = nearRadius; 0: none.
bool isNearPair(Vpl vpl, PrimaryHit x, LightPair pair, float nearRadius) {
  if (nearRadius <= 0.0) return false;  // uniform: brute force's gather pays no distance per pair
  vec3 d = vpl.surface.position - x.surface.position;
  float r2 = nearRadius * nearRadius;
  return dot(d, d) < r2 && pair.receiverPeak * (PI * r2) > 1.0;
}

float rayVisibility(SceneData scene, SurfaceRecord p, SurfaceRecord x) {
  return segmentOccluded(scene, p.position, p.geometricNormal, x.position, x.geometricNormal) ? 0.0 : 1.0;
}

#endif
