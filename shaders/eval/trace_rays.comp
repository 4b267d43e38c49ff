#version 460
#extension GL_GOOGLE_include_directive : require
// Closest-hit and any-hit queries for a list of rays: the device side of the BVH tests and of
// `manylight raybench`.
#include "lib/accumulate.glsl"
#include "lib/bvh.glsl"
#include "eval/eval_types.h"
layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { TraceRaysPush pc; };
layout(buffer_reference, scalar) readonly buffer RayQueries { RayQuery v[]; };
layout(buffer_reference, scalar) writeonly buffer RayResults { RayResult v[]; };

void traceQuery(uint i) {
  SceneData scene = SceneRef(pc.scene).data;
  RayQuery ray = RayQueries(pc.rays).v[i];
  RayResult result = RayResult(-1.0, NO_LIGHT, 0u, 0u);
  for (uint r = 0u; r < pc.repeat; ++r) {
    // The tiny per-repeat nudge keeps the compiler from hoisting the traversal out of the loop.
    float tMax = ray.tMax * (1.0 + float(r) * 1e-7);
    if ((pc.mode & RAY_MODE_CLOSEST) != 0u) {
      Hit hit;
      if (closestHit(scene, ray.origin, ray.direction, tMax, hit)) {
        result.t = hit.t;
        result.triangle = hit.triangle;
      }
    }
    if ((pc.mode & RAY_MODE_ANY) != 0u) result.occluded = occluded(scene, ray.origin, ray.direction, tMax) ? 1u : 0u;
    if ((pc.mode & RAY_MODE_REFLECT) != 0u && result.triangle != NO_LIGHT) {
      TriangleGeometry tri = fetchTriangle(result.triangle);
      vec3 n = normalize(cross(tri.edge1, tri.edge2));
      if (dot(n, ray.direction) > 0.0) n = -n;
      vec3 p = ray.origin + ray.direction * result.t;
      result.occluded = occluded(scene, offsetRayOrigin(scene, p, n), reflect(ray.direction, n), INF) ? 1u : 0u;
    }
  }
  RayResults(pc.results).v[i] = result;
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < pc.rayCount) traceQuery(i);
  flushCounts(pc.counters, noCounts());  // uniform control flow: every invocation gets here
}
