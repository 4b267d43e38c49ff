#version 460
#extension GL_GOOGLE_include_directive : require
// Reference path tracer: one path per pixel for one sample index. Unidirectional, next-event estimation
// with MIS (power heuristic) against BRDF sampling for area lights, NEE alone for punctual lights,
// Russian roulette after `rouletteDepth` bounces and no depth cap unless `maxDepth` > 0.
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "lights.glsl"
#include "random.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { PathTracePush pc; };

// Camera ray through a uniformly jittered point of the pixel (box filter).
void cameraRay(Camera cam, uvec2 pixel, vec2 jitter, out vec3 origin, out vec3 dir) {
  vec2 ndc = (vec2(pixel) + jitter) / vec2(pc.imageSize) * 2.0 - 1.0;
  vec2 screen = vec2(ndc.x * cam.tanHalfFovY * cam.aspect, -ndc.y * cam.tanHalfFovY);
  origin = cam.position;
  dir = normalize(cam.forward + screen.x * cam.right + screen.y * cam.up);
}

// Direct light at s by one light sample, MIS-weighted against the BRDF pdf for area lights.
vec3 estimateDirect(SceneData scene, Surface s, vec3 wo, inout Rng rng, inout uint rays) {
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
  float weight = ls.isDelta ? 1.0 : powerHeuristic(ls.pdf, pdfBrdf(s.brdf, wo, wi));
  return f * wi.z * ls.radiance * (weight / ls.pdf);
}

vec3 tracePath(SceneData scene, vec3 origin, vec3 dir, inout Rng rng, inout uint rays) {
  vec3 radiance = vec3(0.0);
  vec3 throughput = vec3(1.0);
  float brdfPdf = 0.0;  // solid-angle pdf of the BRDF sample that produced the current ray
  for (uint depth = 0u;; ++depth) {
    Hit hit;
    rays += 1u;
    if (!closestHit(scene, origin, dir, INF, hit)) break;
    Surface s = loadSurface(scene, hit, origin, dir);
    if (s.lightIndex != NO_LIGHT && maxComponent(s.emission) > 0.0) {
      float weight = 1.0;
      if (depth > 0u) {
        Light light = Lights(scene.lights).v[s.lightIndex];
        weight = powerHeuristic(brdfPdf, triangleLightPdf(light, origin, s.position, s.geometricNormal));
      }
      radiance += throughput * s.emission * weight;
    }
    if (pc.maxDepth > 0u && depth + 1u >= pc.maxDepth) break;  // maxDepth counts path segments

    vec3 wo = toLocal(s, -dir);
    radiance += throughput * estimateDirect(scene, s, wo, rng, rays);

    BrdfSample bs = sampleBrdf(s.brdf, wo, vec3(rngNext(rng), rngNext2(rng)));
    if (bs.pdf == 0.0) break;
    vec3 wiWorld = toWorld(s, bs.wi);
    if (dot(wiWorld, s.geometricNormal) <= 0.0) break;  // shading normal points through the surface
    throughput *= bs.weight;
    brdfPdf = bs.pdf;
    if (depth + 1u >= pc.rouletteDepth) {
      float survive = min(maxComponent(throughput), 0.95);
      if (rngNext(rng) >= survive) break;
      throughput /= survive;
    }
    origin = offsetRayOrigin(s.position, s.geometricNormal);
    dir = wiWorld;
  }
  return radiance;
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  bool inRange = local < pc.pixelCount;
  uint pixelIndex = pc.pixelOffset + local;
  SceneData scene = SceneRef(pc.scene).data;
  uint rays = 0u;
  uint nonFinite = 0u;
  uint negative = 0u;
  if (inRange) {
    uvec2 pixel = uvec2(pixelIndex % pc.imageSize.x, pixelIndex / pc.imageSize.x);
    Rng rng = rngCreate(pixelIndex, pc.sampleIndex, pc.seed);
    vec3 origin, dir;
    cameraRay(scene.camera, pixel, rngNext2(rng), origin, dir);
    vec3 L = tracePath(scene, origin, dir, rng, rays);
    Vec4s accumulation = Vec4s(pc.accumulation);
    if (!isFinite(L)) {
      nonFinite = 1u;  // dropped and counted, never written into the image
    } else {
      if (any(lessThan(L, vec3(0.0)))) negative = 1u;
      accumulation.v[pixelIndex] += vec4(L, 1.0);
    }
  }
  // One atomic per subgroup instead of one per pixel.
  uint raySum = subgroupAdd(rays);
  uint nonFiniteSum = subgroupAdd(nonFinite);
  uint negativeSum = subgroupAdd(negative);
  if (subgroupElect()) {
    Counters counters = Counters(pc.counters);
    atomicAdd(counters.c.raysLow, raySum);
    if (nonFiniteSum > 0u) atomicAdd(counters.c.nonFiniteSamples, nonFiniteSum);
    if (negativeSum > 0u) atomicAdd(counters.c.negativeSamples, negativeSum);
  }
}
