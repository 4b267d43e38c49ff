#version 460
#extension GL_GOOGLE_include_directive : require
// Gather stage, with clamping (Křivánek, "Clamping"): every pixel's primary hit x sums, over a selection
// of lights p (each entry's light times its weight w_p),
//     w_p * Phi * f_r(incident -> p -> x) * min{c, f_r(p -> x -> wo) G(p <-> x)} * V(p <-> x),
// (virtual spherical lights: the cone integral of vsl.glsl, its receiver integral in the place of f_r G)
// where the min is taken as w1 * f_r G with w1 = min{1, c / max_rgb(f_r G)}, so clamping scales a
// contribution without changing its colour, and what it removes, (1 - w1) * Phi f_r f_r G V, is summed
// too (the energy loss the stats report, and what compensation must add back).
#include "lib/accumulate.glsl"
#include "many_light/light_pair.glsl"
#include "many_light/shadow_maps.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { GatherPush pc; };
layout(constant_id = SPEC_VISIBILITY_MODE) const uint VISIBILITY_MODE = VISIBILITY_SHADOW_MAP;
layout(constant_id = SPEC_VPL_EMISSION_DIFFUSE) const bool VPL_EMISSION_DIFFUSE = false;
layout(constant_id = SPEC_SPHERICAL_LIGHTS) const bool SPHERICAL_LIGHTS = false;
layout(constant_id = SPEC_VSL_SAMPLES) const uint VSL_SAMPLES = 1u;
// Compensation-path vertices instead of primary hits: each adds weight * (its VPL light) to its pixel,
// and several may share a pixel, hence the atomics.
layout(constant_id = SPEC_WEIGHTED_RECEIVERS) const bool WEIGHTED_RECEIVERS = false;
layout(buffer_reference, scalar) readonly buffer ReceiverList { Receiver v[]; };

struct PairCounts {
  uint contributing;
  uint clamped;
  uint compared;
  uint mismatches;
  float absDifference;     // VISIBILITY_COMPARE: see RenderCounters
  float energyDifference;
  float rayEnergy;
};

// vplOrigin: the VPL's ray origin (vplRayOrigin), where its map's rays start; entry: its selection entry.
float shadowVisibility(Vpl vpl, vec3 vplOrigin, uint entry, PrimaryHit x) {
  vec3 d = x.surface.position - vplOrigin;
  vec3 n = x.surface.geometricNormal;
  vec3 t, b;
  shadowFrame(vpl.surface.normal, t, b);
  uint texels = pc.mapSize * pc.mapSize;
  return shadowMapVisibility((entry - pc.depthBaseEntry) * texels, pc.mapSize,
                             vec3(dot(d, t), dot(d, b), dot(d, vpl.surface.normal)),
                             vec3(dot(n, t), dot(n, b), dot(n, vpl.surface.normal)));
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  uint pixel = pc.pixelOffset + local;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  PairCounts pairs = PairCounts(0u, 0u, 0u, 0u, 0.0, 0.0, 0.0);
  // Every invocation walks the whole selection, an invocation past the pixels or without a hit too, so
  // the loop is uniform and the subgroup shares each light's load (loadEntryLightForSubgroup).
  const bool inRange = local < pc.pixelCount;
  PrimaryHit x;
  x.valid = HIT_NONE;
  uint target = pixel;
  if (inRange) {
    if (WEIGHTED_RECEIVERS) {
      Receiver r = ReceiverList(pc.hits).v[pixel];
      x = r.hit;
      target = r.pixel;
    } else {
      x = PrimaryHits(pc.hits).v[pixel];
    }
  }
  const vec3 weight = x.valid != HIT_NONE ? x.weight : vec3(0.0);
  // Spheres' samples per (receiver, light): a pixel's keyed by its frame pixel; a compensation vertex's
  // by its slot in the receiver list (filled in the order paths reach it).
  const uint pairKey = WEIGHTED_RECEIVERS ? pixel : pixelStreamKey(scene.camera, pixel);
  vec3 sum = vec3(0.0), removed = vec3(0.0);
  VplReceiver receiver;
  if (x.valid != HIT_NONE) receiver = vplReceiver(scene, x);
  const bool skipCausticLights = !WEIGHTED_RECEIVERS && pc.causticsApart != 0u && leavesCausticsOut(x);
  LightSelection lights = pc.lights;
  for (uint i = lights.entryOffset; i < lights.entryOffset + lights.entryCount; ++i) {
    Vpl vpl = loadEntryLightForSubgroup(lights, i);
    if (x.valid == HIT_NONE || (skipCausticLights && (vpl.key & LIGHT_KEY_CAUSTIC) != 0u)) continue;
    LightModel model = LightModel(VPL_EMISSION_DIFFUSE, SPHERICAL_LIGHTS, VSL_SAMPLES);
    LightPair pair = lightPair(scene, vpl, x, receiver, model, vslPairSeed(pairKey, vpl, pc.seed));
    counts.nonFinite += pair.nonFinite;
    if (!pair.valid || isNearPair(vpl, x, pair, pc.nearRadius)) continue;  // near pairs: gather_near's
    vec3 vplOrigin = pair.vplOrigin;
    float w1 = min(1.0, pc.clampValue / pair.receiverPeak);  // clampValue = +inf: w1 = 1
    float v;
    if (VISIBILITY_MODE == VISIBILITY_RAY) {
      counts.rays++;
      v = rayVisibility(scene, vpl.surface, x.surface);
    } else {
      v = shadowVisibility(vpl, vplOrigin, i, x);
      // Texels that disagree mark an edge of a shadow, where a map cannot tell an occluder grazed by
      // the receiver's own direction from one its neighbours miss (a closed box seen past its edges).
      if (VISIBILITY_MODE == VISIBILITY_HYBRID && v > 0.0 && v < 1.0) {
        counts.rays++;
        v = rayVisibility(scene, vpl.surface, x.surface);
      }
    }
    if (VISIBILITY_MODE == VISIBILITY_COMPARE) {
      counts.rays++;
      float exact = rayVisibility(scene, vpl.surface, x.surface);
      float energy = dot(pair.full * w1 * weight, vec3(1.0));  // receivers: as they add to the image
      pairs.compared++;
      if ((v >= 0.5) != (exact > 0.5)) pairs.mismatches++;
      pairs.absDifference += abs(v - exact);
      pairs.energyDifference += (v - exact) * energy;
      pairs.rayEnergy += exact * energy;
    }
    if (v <= 0.0) continue;
    vec3 full = pair.full * v;
    if (!isFinite(full)) {
      counts.nonFinite++;
      continue;
    }
    pairs.contributing++;
    if (w1 < 1.0) pairs.clamped++;
    sum += full * w1;
    removed += full * (1.0 - w1);
  }
  if (inRange && WEIGHTED_RECEIVERS) {
    if (isFinite(sum * weight)) {
      atomicAddRgb(pc.indirect, target, sum * weight);
      atomicAddRgb(pc.removed, target, sum * weight);
    } else {
      counts.nonFinite++;
    }
  } else if (inRange && x.valid != HIT_NONE) {
    Vec4s(pc.indirect).v[pixel] += vec4(sum * weight, 0.0);
    Vec4s(pc.removed).v[pixel] += vec4(removed * weight, 0.0);
  }
  flushCounts(pc.counters, counts);
  uint contributing = subgroupAdd(pairs.contributing), clamped = subgroupAdd(pairs.clamped);
  uint compared = subgroupAdd(pairs.compared), mismatches = subgroupAdd(pairs.mismatches);
  if (subgroupElect()) {
    Counters counters = Counters(pc.counters);
    if (WEIGHTED_RECEIVERS) {  // compensation receivers are not pixels: counted apart
      atomicAdd(counters.c.receiverPairsContributing, contributing);
      atomicAdd(counters.c.receiverPairsClamped, clamped);
    } else {
      atomicAdd(counters.c.pairsContributing, contributing);
      atomicAdd(counters.c.pairsClamped, clamped);
    }
    if (compared > 0u) atomicAdd(counters.c.visibilityCompared, compared);
    if (mismatches > 0u) atomicAdd(counters.c.visibilityMismatches, mismatches);
  }
  if (VISIBILITY_MODE == VISIBILITY_COMPARE) {
    float absDifference = subgroupAdd(pairs.absDifference), energyDifference = subgroupAdd(pairs.energyDifference);
    float rayEnergy = subgroupAdd(pairs.rayEnergy);
    if (subgroupElect()) {
      Counters counters = Counters(pc.counters);
      atomicAdd(counters.c.visibilityAbsDifference, absDifference);
      atomicAdd(counters.c.visibilityEnergyDifference, energyDifference);
      atomicAdd(counters.c.visibilityRayEnergy, rayEnergy);
    }
  }
}
