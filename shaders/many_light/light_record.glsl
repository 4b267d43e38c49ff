// The light set's records and the receivers' hits as the passes read them: a light's compact record
// (vpl_types.h's LightRecord) packed and unpacked, the entries of a selection, loads shared across a
// subgroup, and where a light's shadow rays start.
#ifndef LIGHT_RECORD_GLSL
#define LIGHT_RECORD_GLSL
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "lib/packing.glsl"
#include "lib/scene.glsl"
#include "many_light/vpl_types.h"

layout(buffer_reference, scalar) buffer LightRecords { LightRecord v[]; };
layout(buffer_reference, scalar) readonly buffer LightChunks { uint64_t v[]; };
layout(buffer_reference, scalar) readonly buffer LightEntries { LightEntry v[]; };
layout(buffer_reference, scalar) buffer PrimaryHits { PrimaryHit v[]; };

// A virtual point light as the passes use it, unpacked from its LightRecord.
struct Vpl {
  SurfaceRecord surface;
  vec3 incident;  // unit, from the VPL toward where its light came from
  vec3 flux;
  float radius;   // its sphere's, for virtual spherical lights (0 until the light set assigns them)
  uint key;       // its light path and bounce (LightRecord.key)
};

const float HALF_MAX = 65504.0;

LightRecord packLight(Surface s, vec3 incident, vec3 flux, uint key) {
  BrdfParams m = s.brdf;
  m.specularColor = min(m.specularColor, vec3(HALF_MAX));  // glTF bounds it below only; a half would be inf
  return LightRecord(s.position, s.normal, flux, packDirection(s.geometricNormal), packDirection(s.tangent),
                     packDirection(incident), packUnorm2x16(m.baseColor.rg),
                     packUnorm2x16(vec2(m.baseColor.b, m.metallic)), packHalf2x16(m.specularColor.rg),
                     packHalf2x16(vec2(m.specularColor.b, m.specular)), packHalf2x16(m.alpha), 0.0, key);
}

Vpl unpackLight(LightRecord r) {
  vec2 baseB = unpackUnorm2x16(r.baseColorBMetallic), specularB = unpackHalf2x16(r.specularColorBSpecular);
  // The decoded tangent is made orthogonal to the (exact) normal again: the frame's bitangent is their cross.
  vec3 tangent = unpackDirection(r.tangent);
  tangent = normalize(tangent - r.normal * dot(r.normal, tangent));
  SurfaceRecord s = SurfaceRecord(r.position, unpackDirection(r.geometricNormal), r.normal, tangent,
                                  vec3(unpackUnorm2x16(r.baseColorRG), baseB.x), baseB.y,
                                  unpackHalf2x16(r.alpha), specularB.y,
                                  vec3(unpackHalf2x16(r.specularColorRG), specularB.x));
  return Vpl(s, unpackDirection(r.incident), r.flux, r.radius, r.key);
}

// Entry e of a selection: from its list, or the contiguous range's light firstLight + e, weight 1.
// (Not a ?: of the two: glslang then stores the buffer's struct type into the function's, invalid SPIR-V.)
LightEntry selectedEntry(LightSelection selection, uint e) {
  if (selection.entries == 0ul) return LightEntry(selection.firstLight + e, 1.0);
  LightEntry entry = LightEntries(selection.entries).v[e];
  return entry;
}

LightRecord loadLightRecord(LightSelection selection, uint light) {
  uint64_t chunk = LightChunks(selection.chunks).v[light >> selection.chunkShift];
  return LightRecords(chunk).v[light & ((1u << selection.chunkShift) - 1u)];
}

Vpl loadLight(LightSelection selection, uint light) { return unpackLight(loadLightRecord(selection, light)); }

// `hits[index]` for a subgroup that reads the same hit together (row-column sampling's rows: every light
// against one row point), loaded by one invocation as loadEntryLightForSubgroup does.
PrimaryHit loadHitForSubgroup(uint64_t hits, uint index) {
  PrimaryHit x;
  if (subgroupElect()) x = PrimaryHits(hits).v[index];
  SurfaceRecord s = x.surface;
  s = SurfaceRecord(subgroupBroadcastFirst(s.position), subgroupBroadcastFirst(s.geometricNormal),
                    subgroupBroadcastFirst(s.normal), subgroupBroadcastFirst(s.tangent),
                    subgroupBroadcastFirst(s.baseColor), subgroupBroadcastFirst(s.metallic),
                    subgroupBroadcastFirst(s.alpha), subgroupBroadcastFirst(s.specular),
                    subgroupBroadcastFirst(s.specularColor));
  return PrimaryHit(s, subgroupBroadcastFirst(x.wo), subgroupBroadcastFirst(x.valid), subgroupBroadcastFirst(x.weight));
}

// Caustics apart (caustics.h): which pixel hits leave the lights on casters (LIGHT_KEY_CAUSTIC) out of
// their gather. A surface the camera sees that casts none: trace_caustics splats that light (into what
// the camera sees directly). A surface seen in near mirrors: a caster's lobe seen in a mirror is the
// glossy VPLs' spike at its worst (a mirror VPL's lobe through another mirror, weighted by a cluster in
// row-column sampling: single pixels at 200 times their value); its compensation path carries that light
// instead (trace_compensation's carriesCasterLight), and without compensation it is clamped away.
bool leavesCausticsOut(PrimaryHit x) {
  return x.valid == HIT_SEEN_INDIRECTLY || (x.valid == HIT_SEEN_DIRECTLY && !isCausticCaster(fromRecord(x.surface).brdf));
}

// Entry e's light, its flux times the entry's weight, for a subgroup that reads the same entry together
// (the gather: every invocation walks the whole selection; call from uniform control flow). One
// invocation loads it and the others take it by broadcast: lavapipe loads a buffer a word at a time
// for every active invocation, so a record loaded by all eight costs eight times one loaded by one.
Vpl loadEntryLightForSubgroup(LightSelection selection, uint e) {
  LightRecord r;
  float weight;
  if (subgroupElect()) {
    LightEntry entry = selectedEntry(selection, e);
    r = loadLightRecord(selection, entry.light);
    weight = entry.weight;
  }
  r = LightRecord(subgroupBroadcastFirst(r.position), subgroupBroadcastFirst(r.normal), subgroupBroadcastFirst(r.flux),
                  subgroupBroadcastFirst(r.geometricNormal), subgroupBroadcastFirst(r.tangent),
                  subgroupBroadcastFirst(r.incident), subgroupBroadcastFirst(r.baseColorRG),
                  subgroupBroadcastFirst(r.baseColorBMetallic), subgroupBroadcastFirst(r.specularColorRG),
                  subgroupBroadcastFirst(r.specularColorBSpecular), subgroupBroadcastFirst(r.alpha),
                  subgroupBroadcastFirst(r.radius), subgroupBroadcastFirst(r.key));
  Vpl vpl = unpackLight(r);
  vpl.flux *= subgroupBroadcastFirst(weight);
  return vpl;
}

// Where shadow rays of a VPL start: off its surface on the lit side.
vec3 vplRayOrigin(SceneData scene, SurfaceRecord s) { return offsetRayOrigin(scene, s.position, s.geometricNormal); }

#endif
