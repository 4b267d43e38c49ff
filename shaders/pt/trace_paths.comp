#version 460
#extension GL_GOOGLE_include_directive : require
// Reference path tracer: one path per pixel for one sample index. Unidirectional, next-event estimation
// with MIS (power heuristic) against BSDF sampling (the BRDF's, or glass's) for area lights and the environment (which rays that
// leave the scene see), NEE alone for punctual lights,
// Russian roulette after `rouletteDepth` bounces and no depth cap unless `maxDepth` > 0.
#include "lib/accumulate.glsl"
#include "lib/integrator.glsl"
#include "pt/pt_types.h"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { PathTracePush pc; };

// The 2D samples of the first pc.sobolBounces bounces (the point on the light, the BRDF direction) are
// randomized quasi-Monte Carlo points, stratified over the pixel's samples of this render (seeded by
// pc.seed, so a progressive run's iterations stay independent and its error estimate unbiased). The
// rest, and the 1D choices (light, lobe, roulette), are independent.
struct QmcPixel { uint sampleIndex; uint seed; };

vec2 bounceSample2(QmcPixel qmc, uint depth, uint which, inout Rng rng) {
  if (depth >= pc.sobolBounces) return rngNext2(rng);
  return scrambledSobol2(qmc.sampleIndex, pcgHash(qmc.seed ^ (2u * depth + which)));
}

vec3 tracePath(SceneData scene, vec3 origin, vec3 dir, QmcPixel qmc, inout Rng rng, inout uint rays) {
  vec3 radiance = vec3(0.0);
  vec3 throughput = vec3(1.0);
  float brdfPdf = 0.0;  // solid-angle pdf of the BSDF sample that produced the current ray (0: the camera's)
  LightReceiver left = LightReceiver(origin, vec3(0.0, 0.0, 1.0), true);  // the surface the current ray left (the camera: unused)
  vec3 medium = vec3(0.0);  // absorption of the glass the path is inside (glass.glsl), none outside
  for (uint depth = 0u;; ++depth) {
    Hit hit;
    rays += 1u;
    if (!closestHit(scene, origin, dir, INF, hit)) {
      radiance += throughput * environmentReached(scene, dir, brdfPdf);
      break;
    }
    throughput *= transmittance(medium, hit.t);
    Surface s = loadSurface(scene, hit, origin, dir);
    radiance += throughput * emissionReached(scene, s, origin, left, brdfPdf);
    if (pc.maxDepth > 0u && depth + 1u >= pc.maxDepth) break;  // maxDepth counts path segments

    chooseGlassOrBrdf(s, rng);
    vec3 wo = toLocal(s, -dir);
    radiance += throughput * estimateDirectWith(scene, s, wo, true, vec3(rngNext(rng), bounceSample2(qmc, depth, 0u, rng)), rays);

    BrdfSample bs = sampleScattering(s, wo, vec3(rngNext(rng), bounceSample2(qmc, depth, 1u, rng)), true);
    if (bs.pdf == 0.0) break;
    vec3 wiWorld = toWorld(s, bs.wi);
    if (!sameSideAsGeometry(s, bs.wi, wiWorld)) break;  // shading normal points through the surface
    throughput *= bs.weight;
    brdfPdf = bs.pdf;
    medium = mediumAfter(s, bs.wi, medium);
    if (depth + 1u >= pc.rouletteDepth) {
      float survive = min(maxComponent(throughput), 0.95);
      if (rngNext(rng) >= survive) break;
      throughput /= survive;
    }
    left = receiverOf(s);
    origin = offsetRayOrigin(scene, s.position, leavingNormal(s, wiWorld));
    dir = wiWorld;
  }
  return radiance;
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  uint pixelIndex = pc.pixelOffset + local;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  if (local < pc.pixelCount) {
    const uint key = pixelStreamKey(scene.camera, pixelIndex);
    Rng rng = rngCreate(key, pc.sampleIndex, pc.seed);
    vec3 origin, dir;
    vec2 jitter = pixelJitter(key, pc.pixelSamples.first + pc.sampleIndex, pc.pixelSamples.seed);
    cameraRay(scene.camera, framePixel(scene.camera, pixelIndex), jitter, origin, dir);
    QmcPixel qmc = QmcPixel(pc.sampleIndex, pcgHash(key ^ pcgHash(pc.seed ^ 0x3c6ef372u)));
    vec3 L = tracePath(scene, origin, dir, qmc, rng, counts.rays);
    accumulateSample(Vec4s(pc.accumulation), pixelIndex, L, counts);
  }
  flushCounts(pc.counters, counts);
}
