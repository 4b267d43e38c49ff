// A (receiver, light) pair: what every gather computes for a light at a receiver, point or spherical,
// the receiver factor clamping bounds, and whether row-column sampling's near field takes the pair.
#ifndef LIGHT_PAIR_GLSL
#define LIGHT_PAIR_GLSL
#include "lib/film.glsl"
#include "many_light/light_record.glsl"
#include "many_light/vsl.glsl"

// Spheres are never smaller than this fraction of the scene's scale: below it a sphere is a point for
// float arithmetic, and 1 / (pi r^2) would overflow.
const float VSL_MIN_RADIUS = 1e-6;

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
