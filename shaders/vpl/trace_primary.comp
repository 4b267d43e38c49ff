#version 460
#extension GL_GOOGLE_include_directive : require
// Camera rays of one pixel sample for the many-light methods: emission seen directly plus direct light
// by next-event estimation (as in the path tracer) go into `direct`; the hit itself is stored for the
// gather passes, which add the indirect light.
#include "accumulate.glsl"
#include "integrator.glsl"
#include "vpl.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { TracePrimaryPush pc; };

void main() {
  uint local = gl_GlobalInvocationID.x;
  uint pixelIndex = pc.pixelOffset + local;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  if (local < pc.pixelCount) {
    uvec2 pixel = uvec2(pixelIndex % pc.imageSize.x, pixelIndex / pc.imageSize.x);
    Rng rng = rngCreate(pixelIndex, pc.sampleIndex, pc.seed);
    vec3 origin, dir;
    vec2 jitter = pixelJitter(pixelIndex, pc.pixelSamples.first + pc.sampleIndex, pc.pixelSamples.seed);
    cameraRay(scene.camera, pc.imageSize, pixel, jitter, origin, dir);
    PrimaryHit record;
    record.valid = 0u;
    vec3 L = vec3(0.0);
    Hit hit;
    counts.rays++;
    if (closestHit(scene, origin, dir, INF, hit)) {
      Surface s = loadSurface(scene, hit, origin, dir);
      vec3 wo = toLocal(s, -dir);
      L = s.emission;
      vec3 direct = vec3(0.0);
      for (uint i = 0u; i < pc.directSamples; ++i) direct += estimateDirect(scene, s, wo, false, rng, counts.rays);
      L += direct / float(max(pc.directSamples, 1u));
      record.surface = toRecord(s);
      record.wo = -dir;
      record.valid = 1u;
    }
    PrimaryHits(pc.hits).v[pixelIndex] = record;
    accumulateSample(Vec4s(pc.direct), pixelIndex, L, counts);
  }
  flushCounts(pc.counters, counts);
}
