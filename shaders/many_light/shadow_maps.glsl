// A light's hemi-octahedral depth map: how its hemisphere maps onto the map (render_shadow_maps writes
// it), and the lookup a gather makes through it.
#ifndef SHADOW_MAPS_GLSL
#define SHADOW_MAPS_GLSL
#include "lib/common.glsl"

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
// disagrees less than the first version on the Cornell box and leaks less into a closed box (docs/methods/vpl.md).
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
// Written out, not looped: see the loop budget in docs/lavapipe.md.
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

#endif
