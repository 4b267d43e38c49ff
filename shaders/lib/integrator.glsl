// Pieces every camera-side estimator shares: camera rays and next-event estimation.
#ifndef INTEGRATOR_GLSL
#define INTEGRATOR_GLSL
#include "lib/film.glsl"
#include "lib/lights.glsl"
#include "lib/random.glsl"

// The jitter of a pixel's sample `index` (counted over a progressive run's iterations): point `index` of
// the R2 sequence (Roberts' lattice on the plastic number, whose every prefix covers the pixel evenly),
// shifted per pixel by a hash of `seed` (a Cranley-Patterson rotation: each point alone is uniform, so
// every estimate stays unbiased). In 32-bit fixed point, so it is exact at any index.
vec2 pixelJitter(uint pixelIndex, uint index, uint seed) {
  Rng hash = rngCreate(pixelIndex, 0x2a5e11edu, seed ^ 0x6a09e667u);  // apart from the samples' streams
  uvec2 rotation = uvec2(rngNextUint(hash), rngNextUint(hash));
  uvec2 point = rotation + index * uvec2(3242174889u, 2447445414u);  // 2^32 / g, 2^32 / g^2, g = 1.32471...
  return vec2(unitFloat(point.x), unitFloat(point.y));
}

// Camera ray through a jittered point of a pixel of the whole frame (box filter).
void cameraRay(Camera cam, uvec2 pixel, vec2 jitter, out vec3 origin, out vec3 dir) {
  vec2 ndc = (vec2(pixel) + jitter) / vec2(cam.frameSize) * 2.0 - 1.0;
  vec2 screen = vec2(ndc.x * cam.tanHalfFovY * cam.aspect, -ndc.y * cam.tanHalfFovY);
  origin = cam.position;
  dir = normalize(cam.forward + screen.x * cam.right + screen.y * cam.up);
}

// s as a light sample's receiver: only glass lets light in from behind (its transmission).
LightReceiver receiverOf(Surface s) { return LightReceiver(s.position, s.geometricNormal, s.isGlass); }

// Direct light at s by one light sample. With misWithBrdf the sample of an area light is weighted by the
// power heuristic against BRDF sampling (the path tracer also finds emitters by BRDF samples); without,
// it stands alone (weight 1).
// `u` picks the light (x) and the point on it (yz).
vec3 estimateDirectWith(SceneData scene, Surface s, vec3 wo, bool misWithBrdf, vec3 u, inout uint rays) {
  if (scene.lightCount == 0u) return vec3(0.0);
  LightSample ls = sampleLight(scene, receiverOf(s), u);
  // Only glass lets light in from behind (its transmission).
  if (!(ls.pdf > 0.0) || (!s.isGlass && dot(ls.direction, s.geometricNormal) <= 0.0)) return vec3(0.0);
  vec3 wi = toLocal(s, ls.direction);
  if (s.isGlass && !sameSideAsGeometry(s, wi, ls.direction)) return vec3(0.0);
  vec3 f = evalScattering(s, wo, wi, true);
  if (maxComponent(f * ls.radiance) <= 0.0) return vec3(0.0);
  rays += 1u;
  vec3 n = leavingNormal(s, ls.direction);
  bool blocked = isinf(ls.distance)  // directional: a ray to infinity
                     ? occluded(scene, offsetRayOrigin(scene, s.position, n), ls.direction, INF)
                     : segmentOccluded(scene, s.position, n, ls.position, ls.normal);
  if (blocked) return vec3(0.0);
  float weight = ls.isDelta || !misWithBrdf ? 1.0 : powerHeuristic(ls.pdf, pdfScattering(s, wo, wi));
  return f * abs(wi.z) * ls.radiance * (weight / ls.pdf);
}

// What a scattered ray that reaches an emitter adds, MIS-weighted against the light sample that could
// have drawn it (the power heuristic, as estimateDirectWith weighs that sample) where the ray was drawn
// from a BSDF of pdf scatterPdf (0: a camera ray, weight 1). `from` is where the ray left, the surface
// `left` the light sample chose its light for (receiverOf).
vec3 emissionReached(SceneData scene, Surface reached, vec3 from, LightReceiver left, float scatterPdf) {
  if (reached.lightIndex == NO_LIGHT || !(maxComponent(reached.emission) > 0.0)) return vec3(0.0);
  if (scatterPdf == 0.0) return reached.emission;
  Light light = fetchLight(reached.lightIndex);
  float selection = lightChoiceProbability(scene, reached.lightIndex, light, left);
  return reached.emission * powerHeuristic(scatterPdf, triangleLightPdf(selection, light, from, reached.position, reached.geometricNormal));
}

// The same for a ray that leaves the scene: the environment it sees.
vec3 environmentReached(SceneData scene, vec3 dir, float scatterPdf) {
  if (!hasEnvironment(scene)) return vec3(0.0);
  float density;
  vec3 Le = environmentRadiance(scene, dir, density);
  return scatterPdf == 0.0 ? Le : Le * powerHeuristic(scatterPdf, environmentLightPdf(scene, density));
}

// The same with the sample drawn from rng, none drawn when there is no light (the stream stays the same).
vec3 estimateDirect(SceneData scene, Surface s, vec3 wo, bool misWithBrdf, inout Rng rng, inout uint rays) {
  if (scene.lightCount == 0u) return vec3(0.0);
  return estimateDirectWith(scene, s, wo, misWithBrdf, vec3(rngNext(rng), rngNext2(rng)), rays);
}
#endif
