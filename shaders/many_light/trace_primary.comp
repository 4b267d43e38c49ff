#version 460
#extension GL_GOOGLE_include_directive : require
// Camera rays of one pixel sample for the many-light methods: emission (or the environment) seen
// directly plus direct light by next-event estimation (as in the path tracer) go into `direct`; the hit
// itself is stored for the gather passes, which add the indirect light. A near mirror's pixel follows
// its reflection (PrimaryHit): the surface reached is stored, and its direct light added, times the
// mirror's weight.
#include "lib/accumulate.glsl"
#include "lib/integrator.glsl"
#include "many_light/light_record.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { TracePrimaryPush pc; };

// Next-event estimation at s: this dispatch's light samples, over all of them (the parts add up to
// their mean). The first part draws them from the pixel's stream `rng`, which then samples the mirrors'
// reflections; every other part from its own stream `partRng`, and moves `rng` on as the first part's
// samples do (3 draws each), so that every part follows the same reflections to the same surfaces.
vec3 directLight(SceneData scene, Surface s, vec3 wo, inout Rng rng, inout Rng partRng, inout uint rays) {
  const bool firstPart = pc.directFirst == 0u;
  if (!firstPart && scene.lightCount > 0u) rngAdvance(rng, 3u * pc.directPart);
  vec3 direct = vec3(0.0);
  for (uint i = 0u; i < pc.directCount; ++i)
    direct += firstPart ? estimateDirect(scene, s, wo, s.isGlass, rng, rays) : estimateDirect(scene, s, wo, s.isGlass, partRng, rays);
  return direct / float(max(pc.directSamples, 1u));
}

// Whether the pixel's path goes on through s: a near mirror where mirrors are followed, glass always.
bool followsThrough(Surface s, uint bounce) {
  if (s.isGlass) return bounce < MAX_GLASS_BOUNCES;
  return pc.throughNearMirrors != 0u && bounce < MAX_MIRROR_BOUNCES && isCausticCaster(s.brdf);
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  uint pixelIndex = pc.pixelOffset + local;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  if (local < pc.pixelCount) {
    const uint key = pixelStreamKey(scene.camera, pixelIndex);
    Rng rng = rngCreate(key, pc.sampleIndex, pc.seed);
    Rng partRng = rngCreate(key, pc.sampleIndex, pc.seed ^ (pc.directFirst * 0x9e3779b9u));
    const bool firstPart = pc.directFirst == 0u;
    vec3 origin, dir;
    vec2 jitter = pixelJitter(key, pc.pixelSamples.first + pc.sampleIndex, pc.pixelSamples.seed);
    cameraRay(scene.camera, framePixel(scene.camera, pixelIndex), jitter, origin, dir);
    PrimaryHit record;
    record.valid = HIT_NONE;
    vec3 L = vec3(0.0);
    Hit hit;
    counts.rays++;
    if (closestHit(scene, origin, dir, INF, hit)) {
      Surface s = loadSurface(scene, hit, origin, dir);
      chooseGlassOrBrdf(s, rng);  // the same draw in every part: the streams stay together
      vec3 wo = toLocal(s, -dir);
      L = (firstPart ? s.emission : vec3(0.0)) + directLight(scene, s, wo, rng, partRng, counts.rays);
      uint seenAs = HIT_SEEN_DIRECTLY;
      vec3 weight = vec3(1.0);
      vec3 medium = vec3(0.0);
      // Near mirrors and glass: the pixel sees the gather of the surface its reflection (or refraction)
      // reaches (PrimaryHit). A near mirror's own direct light is next-event estimated above, so an
      // emitter its reflection reaches adds nothing (it would count that light twice); glass weighs the
      // two by MIS (its smooth lobe would leave the light samples' estimate all fireflies). The surface
      // reached adds its direct light.
      for (uint bounce = 0u; followsThrough(s, bounce); ++bounce) {
        seenAs = HIT_NONE;  // until the reflection reaches a surface
        BrdfSample bs = sampleScattering(s, wo, vec3(rngNext(rng), rngNext2(rng)), true);
        vec3 scattered = toWorld(s, bs.wi);
        if (bs.pdf == 0.0 || !sameSideAsGeometry(s, bs.wi, scattered)) break;
        float misPdf = s.isGlass ? bs.pdf : 0.0;
        origin = offsetRayOrigin(scene, s.position, leavingNormal(s, scattered));
        weight *= bs.weight;
        medium = mediumAfter(s, bs.wi, medium);
        counts.rays++;
        if (!closestHit(scene, origin, scattered, INF, hit)) {
          if (misPdf > 0.0 && firstPart) L += weight * environmentReached(scene, scattered, misPdf);
          break;
        }
        dir = scattered;
        weight *= transmittance(medium, hit.t);
        LightReceiver left = receiverOf(s);
        s = loadSurface(scene, hit, origin, dir);
        if (misPdf > 0.0 && firstPart) L += weight * emissionReached(scene, s, origin, left, misPdf);
        chooseGlassOrBrdf(s, rng);
        wo = toLocal(s, -dir);
        L += weight * directLight(scene, s, wo, rng, partRng, counts.rays);
        seenAs = HIT_SEEN_INDIRECTLY;
      }
      if (s.isGlass) seenAs = HIT_NONE;  // glass holds no record (the gather has no BTDF)
      if (seenAs != HIT_NONE) {
        record.surface = toRecord(s);
        record.wo = -dir;
        record.weight = weight;
      }
      record.valid = seenAs;
    } else if (hasEnvironment(scene) && firstPart) {  // the camera sees the environment, nothing to gather
      float density;
      L = environmentRadiance(scene, dir, density);
    }
    if (firstPart) {
      PrimaryHits(pc.hits).v[pixelIndex] = record;
      accumulateSample(Vec4s(pc.direct), pixelIndex, L, counts);
    } else {
      accumulateLight(Vec4s(pc.direct), pixelIndex, L, counts);
    }
  }
  flushCounts(pc.counters, counts);
}
