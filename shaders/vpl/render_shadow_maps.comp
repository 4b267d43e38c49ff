#version 460
#extension GL_GOOGLE_include_directive : require
// Visibility stage: one hemi-octahedral depth map per selected light (or receiver point), rendered by
// compute, every texel one closest-hit ray through the BVH from the point into its hemisphere.
#include "accumulate.glsl"
#include "vpl.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { ShadowMapPush pc; };

void main() {
  uint index = gl_GlobalInvocationID.x;
  uint texels = pc.mapSize * pc.mapSize;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  LightSelection lights = pc.lights;
  if (index < lights.entryCount * texels) {
    uint entry = index / texels, texel = index % texels;
    uint selected = lights.entryOffset + entry;
    SurfaceRecord s;  // (if/else, not ?: with a buffer's struct: see selectedEntry)
    if (pc.points != 0ul)
      s = PrimaryHits(pc.points).v[Uints(pc.pointIndices).v[selected]].surface;
    else
      s = loadLight(lights, selectedEntry(lights, selected).light).surface;
    vec2 e = (vec2(texel % pc.mapSize, texel / pc.mapSize) + 0.5) / float(pc.mapSize) * 2.0 - 1.0;
    vec3 local = hemiOctDecode(e);
    vec3 t, b;
    shadowFrame(s.normal, t, b);
    vec3 dir = local.x * t + local.y * b + local.z * s.normal;
    Hit hit;
    counts.rays++;
    // A direction under the geometric surface (shading normals tilt) sees the surface itself: depth 0.
    bool above = dot(dir, s.geometricNormal) > 0.0;
    bool found = above && closestHit(scene, vplRayOrigin(scene, s), dir, INF, hit);
    Floats(pc.depths).v[index] = !above ? 0.0 : found ? hit.t : NO_OCCLUDER;
  }
  flushCounts(pc.counters, counts);
}
