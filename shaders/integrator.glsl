// Pieces every camera-side estimator shares: camera rays and next-event estimation.
#ifndef INTEGRATOR_GLSL
#define INTEGRATOR_GLSL
#include "lights.glsl"
#include "random.glsl"

// Camera ray through a uniformly jittered point of the pixel (box filter).
void cameraRay(Camera cam, uvec2 imageSize, uvec2 pixel, vec2 jitter, out vec3 origin, out vec3 dir) {
  vec2 ndc = (vec2(pixel) + jitter) / vec2(imageSize) * 2.0 - 1.0;
  vec2 screen = vec2(ndc.x * cam.tanHalfFovY * cam.aspect, -ndc.y * cam.tanHalfFovY);
  origin = cam.position;
  dir = normalize(cam.forward + screen.x * cam.right + screen.y * cam.up);
}

// Direct light at s by one light sample. With misWithBrdf the sample of an area light is weighted by the
// power heuristic against BRDF sampling (the path tracer also finds emitters by BRDF samples); without,
// it stands alone (weight 1).
vec3 estimateDirect(SceneData scene, Surface s, vec3 wo, bool misWithBrdf, inout Rng rng, inout uint rays) {
  if (scene.lightCount == 0u) return vec3(0.0);
  LightSample ls = sampleLight(scene, s.position, vec3(rngNext(rng), rngNext2(rng)));
  if (!(ls.pdf > 0.0) || dot(ls.direction, s.geometricNormal) <= 0.0) return vec3(0.0);
  vec3 wi = toLocal(s, ls.direction);
  vec3 f = evalBrdf(s.brdf, wo, wi);
  if (maxComponent(f * ls.radiance) <= 0.0) return vec3(0.0);
  vec3 origin = offsetRayOrigin(s.position, s.geometricNormal);
  // Stop a shadow ray just short of an area light, so it does not hit the light itself.
  float tMax = ls.isDelta ? ls.distance : ls.distance * (1.0 - 1e-4);
  rays += 1u;
  if (occluded(scene, origin, ls.direction, tMax)) return vec3(0.0);
  float weight = ls.isDelta || !misWithBrdf ? 1.0 : powerHeuristic(ls.pdf, pdfBrdf(s.brdf, wo, wi));
  return f * wi.z * ls.radiance * (weight / ls.pdf);
}
#endif
