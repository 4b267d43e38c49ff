#version 460
#extension GL_GOOGLE_include_directive : require
// Row-column sampling's near field (near_field.h), gathered exactly: one invocation per candidate
// (pixel, light) pair, the same clamped contribution the brute-force gather computes, for the pairs that
// are near (isNearPair: the rows and the columns leave exactly those out), seen through a shadow ray
// (a near pair's visibility by its light's shadow map differs from the ray's by relMSE 1e-8: docs/methods/mrcs.md).
#include "lib/accumulate.glsl"
#include "many_light/light_pair.glsl"
#include "many_light/mrcs_types.h"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { NearPush pc; };
layout(buffer_reference, scalar) readonly buffer NearCandidates { NearCandidate v[]; };
layout(constant_id = SPEC_SPHERICAL_LIGHTS) const bool SPHERICAL_LIGHTS = false;
layout(constant_id = SPEC_VSL_SAMPLES) const uint VSL_SAMPLES = 1u;

void main() {
  uint local = gl_GlobalInvocationID.x;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  uint near = 0u, clamped = 0u;
  if (local < pc.candidateCount) {
    NearCandidate candidate = NearCandidates(pc.candidates).v[pc.candidateOffset + local];
    PrimaryHit x = PrimaryHits(pc.hits).v[candidate.pixel];
    Vpl vpl = loadLight(pc.lights, candidate.light);
    bool left = x.valid == HIT_NONE ||
                (pc.causticsApart != 0u && (vpl.key & LIGHT_KEY_CAUSTIC) != 0u && leavesCausticsOut(x));
    if (!left) {
      VplReceiver receiver = vplReceiver(scene, x);
      LightModel model = LightModel(pc.diffuseEmission != 0u, SPHERICAL_LIGHTS, VSL_SAMPLES);
      LightPair pair = lightPair(scene, vpl, x, receiver, model, vslPairSeed(pixelStreamKey(scene.camera, candidate.pixel), vpl, pc.seed));
      counts.nonFinite += pair.nonFinite;
      if (pair.valid && isNearPair(vpl, x, pair, pc.nearRadius)) {
        counts.rays++;
        float v = rayVisibility(scene, vpl.surface, x.surface);
        float w1 = min(1.0, pc.clampValue / pair.receiverPeak);
        vec3 full = pair.full * v * x.weight;
        if (!isFinite(full)) {
          counts.nonFinite++;
        } else if (v > 0.0) {
          near++;
          if (w1 < 1.0) clamped++;
          atomicAddRgb(pc.indirect, candidate.pixel, full * w1);
          atomicAddRgb(pc.removed, candidate.pixel, full * (1.0 - w1));
        }
      }
    }
  }
  flushCounts(pc.counters, counts);
  near = subgroupAdd(near);
  clamped = subgroupAdd(clamped);
  if (subgroupElect() && near > 0u) {
    Counters counters = Counters(pc.counters);
    atomicAdd(counters.c.pairsContributing, near);
    atomicAdd(counters.c.pairsClamped, clamped);
    atomicAdd(counters.c.nearPairs, near);
  }
}
