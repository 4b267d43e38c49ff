#version 460
#extension GL_GOOGLE_include_directive : require
// Row-column sampling, the rows: every light of a range against a block of row points (pixels' primary
// hits), the same clamped contribution the gather of the columns computes, seen through a shadow ray or
// the row's shadow map. Each invocation is one light and adds its block's part of |rho_j|^2 and P rho_j to its
// reduced column; the blocks are dispatched one after another, so no atomics are needed.
#include "lib/accumulate.glsl"
#include "many_light/light_pair.glsl"
#include "many_light/shadow_maps.glsl"
#include "many_light/mrcs_types.h"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { RowsPush pc; };
layout(constant_id = SPEC_SPHERICAL_LIGHTS) const bool SPHERICAL_LIGHTS = false;
layout(constant_id = SPEC_VSL_SAMPLES) const uint VSL_SAMPLES = 1u;

// The row's map looked up toward the light: visibility is symmetric, so the light is the "receiver" of a
// map at the row point (the same receiver-plane lookup as the lights' maps, with the light's geometric
// normal as the receiver's plane).
// rowOrigin: where the row map's rays start (the receiver's ray origin).
float rowMapVisibility(Vpl vpl, PrimaryHit x, vec3 rowOrigin, uint row) {
  vec3 d = vpl.surface.position - rowOrigin, n = vpl.surface.geometricNormal;
  vec3 t, b;
  shadowFrame(x.surface.normal, t, b);
  vec3 z = x.surface.normal;
  return shadowMapVisibility((row - pc.rowMapBase) * pc.mapSize * pc.mapSize, pc.mapSize,
                             vec3(dot(d, t), dot(d, b), dot(d, z)), vec3(dot(n, t), dot(n, b), dot(n, z)));
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  LightSelection lights = pc.lights;
  // Every invocation walks every row, one past the lights too, so the loop is uniform and the subgroup
  // shares each row's hit (loadHitForSubgroup).
  const bool inRange = local < lights.entryCount;
  Vpl vpl;
  uint column = 0u;
  if (inRange) {
    LightEntry entry = selectedEntry(lights, lights.entryOffset + local);
    vpl = loadLight(lights, entry.light);
    column = entry.light * MRCS_COLUMN_FLOATS;
  }
  Floats columns = Floats(pc.columns);
  float norm2 = 0.0;
  float projected[MRCS_PROJECTION_DIMS];
  for (uint d = 0u; d < MRCS_PROJECTION_DIMS; ++d) projected[d] = 0.0;
  const uint projectionHash = pcgHash(pc.projectionSeed);
  for (uint r = pc.rowOffset; r < pc.rowOffset + pc.rowCount; ++r) {
    uint pixel = 0u;
    if (subgroupElect()) pixel = Uints(pc.rowPixels).v[r];
    pixel = subgroupBroadcastFirst(pixel);
    PrimaryHit x = loadHitForSubgroup(pc.hits, pixel);
    if (!inRange || x.valid == HIT_NONE) continue;
    if (pc.causticsApart != 0u && (vpl.key & LIGHT_KEY_CAUSTIC) != 0u && leavesCausticsOut(x))
      continue;  // the caustic's light is trace_caustics' (caustics.h), in the rows as in the columns
    VplReceiver receiver = vplReceiver(scene, x);
    LightModel model = LightModel(pc.diffuseEmission != 0u, SPHERICAL_LIGHTS, VSL_SAMPLES);
    LightPair pair = lightPair(scene, vpl, x, receiver, model, vslPairSeed(pixelStreamKey(scene.camera, pixel), vpl, pc.seed));
    counts.nonFinite += pair.nonFinite;
    if (!pair.valid || isNearPair(vpl, x, pair, pc.nearRadius)) continue;  // gather_near's, as in the columns
    float w1 = min(1.0, pc.clampValue / pair.receiverPeak);
    float v;
    if (pc.rowMaps == 0ul) {
      counts.rays++;
      v = rayVisibility(scene, vpl.surface, x.surface);
    } else {
      v = rowMapVisibility(vpl, x, receiver.rayOrigin, r);
    }
    if (v <= 0.0) continue;
    vec3 c = pair.full * (w1 * v) * x.weight;  // the pixel's entry: through a near mirror, times its weight
    if (!isFinite(c)) {
      counts.nonFinite++;
      continue;
    }
    norm2 += dot(c, c);
    // Row r's 3 x 8 entries of P (mrcs_types.h): bit d + 8 channel of one hash is the sign of entry
    // (channel, d).
    uint signs = pcgHash(r ^ projectionHash);
    for (uint d = 0u; d < MRCS_PROJECTION_DIMS; ++d) {
      vec3 sign = vec3(((uvec3(signs) >> uvec3(d, d + 8u, d + 16u)) & 1u) * 2u) - 1.0;
      projected[d] += dot(sign, c) * inversesqrt(float(MRCS_PROJECTION_DIMS));
    }
  }
  if (inRange) {
    columns.v[column] += norm2;
    for (uint d = 0u; d < MRCS_PROJECTION_DIMS; ++d) columns.v[column + 1u + d] += projected[d];
  }
  flushCounts(pc.counters, counts);
}
