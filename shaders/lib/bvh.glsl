// BVH traversal for closest hits and any-hit shadow rays. No ray queries on lavapipe, so this is ours.
// Each step fetches one node holding both children's quantized boxes (scene_types.h: BvhNode), tests
// both, and goes to the nearer child first; a fixed stack (the builder bounds the tree depth); slab tests
// against a precomputed inverse direction, so there is no division in the loop.
#ifndef BVH_GLSL
#define BVH_GLSL
#include "common.glsl"

// Must be >= the depth the host builder allows (bvh.h: kMaxBvhDepth).
#define BVH_STACK_SIZE 64

struct Hit {
  float t;
  uint triangle;
  vec2 barycentric;  // (u, v) of Möller–Trumbore: p = v0 + u * edge1 + v * edge2
};

// Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray Tracing Gems, ch. 6):
// move p off the surface along the geometric normal n (on the side the ray leaves) by 256 ulps of p's
// coordinates, and by a fixed epsilon near the origin where ulps are too small. Their constants are for
// a scene of unit size; here the near-origin epsilon is relative to the scene's size (SceneData.scale),
// so a scene in millimetres offsets exactly as the same scene in metres. n = 0 leaves p where it is.
vec3 offsetRayOrigin(SceneData scene, vec3 p, vec3 n) {
  float originEpsilon = scene.scale * (1.0 / 32.0);
  float floatScale = scene.scale * (1.0 / 65536.0);
  const float intScale = 256.0;
  ivec3 offsetInt = ivec3(intScale * n);
  vec3 pInt = vec3(intBitsToFloat(floatBitsToInt(p.x) + (p.x < 0.0 ? -offsetInt.x : offsetInt.x)),
                   intBitsToFloat(floatBitsToInt(p.y) + (p.y < 0.0 ? -offsetInt.y : offsetInt.y)),
                   intBitsToFloat(floatBitsToInt(p.z) + (p.z < 0.0 ? -offsetInt.z : offsetInt.z)));
  return vec3(abs(p.x) < originEpsilon ? p.x + floatScale * n.x : pInt.x,
              abs(p.y) < originEpsilon ? p.y + floatScale * n.y : pInt.y,
              abs(p.z) < originEpsilon ? p.z + floatScale * n.z : pInt.z);
}

// Entry distance into the box, or INF when the ray misses it within [0, tMax].
float intersectBox(vec3 boundsMin, vec3 boundsMax, vec3 invDir, vec3 originTimesInvDir, float tMax) {
  vec3 t0 = fma(boundsMin, invDir, -originTimesInvDir);
  vec3 t1 = fma(boundsMax, invDir, -originTimesInvDir);
  vec3 tNear = min(t0, t1);
  vec3 tFar = max(t0, t1);
  float enter = max(max(tNear.x, tNear.y), max(tNear.z, 0.0));
  float leave = min(min(tFar.x, tFar.y), min(tFar.z, tMax));
  return enter <= leave ? enter : INF;
}

bool intersectTriangle(TriangleGeometry tri, vec3 origin, vec3 dir, float tMax, out float t, out vec2 uv) {
  vec3 p = cross(dir, tri.edge2);
  float det = dot(tri.edge1, p);
  float invDet = 1.0 / det;  // det == 0 gives inf/NaN below, which every comparison rejects
  vec3 s = origin - tri.v0;
  float u = dot(s, p) * invDet;
  if (!(u >= 0.0 && u <= 1.0)) return false;
  vec3 q = cross(s, tri.edge1);
  float v = dot(dir, q) * invDet;
  if (!(v >= 0.0 && u + v <= 1.0)) return false;
  t = dot(tri.edge2, q) * invDet;
  uv = vec2(u, v);
  return t > 0.0 && t < tMax;
}

// The traversal reads its nodes and triangles as 64-bit words, not as structs: lavapipe loads a buffer
// one component at a time, lane by lane, so a 64-bit component halves the loads of 32-bit ones (a node
// or a triangle is five loads, not nine or ten).
layout(buffer_reference, scalar) readonly buffer Words64 { uint64_t v[]; };

// Five 64-bit words from index * 40 bytes, as ten 32-bit ones.
void fetchTenWords(uint64_t address, uint index, out uvec4 a, out uvec4 b, out uvec2 c) {
  Words64 words = Words64(address);
  uint base = index * 5u;
  a = uvec4(unpack32(words.v[base]), unpack32(words.v[base + 1u]));
  b = uvec4(unpack32(words.v[base + 2u]), unpack32(words.v[base + 3u]));
  c = unpack32(words.v[base + 4u]);
}

BvhNode fetchNode(uint64_t nodes, uint index) {
  uvec4 a, b;
  uvec2 c;
  fetchTenWords(nodes, index, a, b, c);
  return BvhNode(uintBitsToFloat(a.xyz), a.w, b.xyz, uvec2(b.w, c.x), c.y);
}

TriangleGeometry fetchTriangle(uint64_t triangles, uint index) {
  uvec4 a, b;
  uvec2 c;
  fetchTenWords(triangles, index, a, b, c);
  return TriangleGeometry(uintBitsToFloat(a.xyz), uintBitsToFloat(uvec3(a.w, b.xy)), uintBitsToFloat(uvec3(b.zw, c.x)), c.y);
}

// Both children's boxes of a node, decoded from its grid: origin + q * step, exact but for one rounding
// (step is a power of two), as the host's decodeChildBox; rounded outward by the builder.
void decodeChildBoxes(BvhNode node, out vec3 lo0, out vec3 hi0, out vec3 lo1, out vec3 hi1) {
  vec3 step = uintBitsToFloat(((uvec3(node.stepExponents) >> uvec3(0u, 8u, 16u)) & 0xffu) << 23u);
  uvec3 q = node.quantizedBounds;
  lo0 = node.origin + vec3(q & 0xffu) * step;
  hi0 = node.origin + vec3((q >> 8u) & 0xffu) * step;
  lo1 = node.origin + vec3((q >> 16u) & 0xffu) * step;
  hi1 = node.origin + vec3(q >> 24u) * step;
}

// Closest hit in (0, tMax) or, with anyHit, the first hit found. Returns whether anything was hit.
bool traceRay(SceneData scene, vec3 origin, vec3 dir, float tMax, bool anyHit, out Hit hit) {
  // A zero component would give 0 * inf = NaN in the slab test; a tiny one gives huge but finite slabs.
  vec3 safeDir = mix(dir, vec3(1e-30), lessThan(abs(dir), vec3(1e-30)));
  vec3 invDir = 1.0 / safeDir;
  vec3 originTimesInvDir = origin * invDir;

  hit.t = tMax;
  hit.triangle = NO_LIGHT;
  hit.barycentric = vec2(0.0);
  uint stack[BVH_STACK_SIZE];
  uint stackSize = 0u;
  uint reference = 0u;  // the root
  while (true) {
    if ((reference & BVH_LEAF) != 0u) {
      uint first = reference & BVH_LEAF_FIRST_MASK;
      uint end = first + ((reference & ~BVH_LEAF) >> BVH_LEAF_COUNT_SHIFT);
      for (uint i = first; i < end; ++i) {
        float t;
        vec2 uv;
        if (intersectTriangle(fetchTriangle(scene.triangles, i), origin, dir, hit.t, t, uv)) {
          hit.t = t;
          hit.triangle = i;
          hit.barycentric = uv;
          if (anyHit) return true;
        }
      }
    } else {
      BvhNode node = fetchNode(scene.nodes, reference);
      vec3 lo0, hi0, lo1, hi1;
      decodeChildBoxes(node, lo0, hi0, lo1, hi1);
      float tNear = intersectBox(lo0, hi0, invDir, originTimesInvDir, hit.t);
      float tFar = intersectBox(lo1, hi1, invDir, originTimesInvDir, hit.t);
      uint near = node.children.x;
      uint far = node.children.y;
      if (tFar < tNear) {
        float ts = tNear; tNear = tFar; tFar = ts;
        uint ns = near; near = far; far = ns;
      }
      if (tNear != INF) {
        if (tFar != INF) stack[stackSize++] = far;
        reference = near;
        continue;
      }
    }
    if (stackSize == 0u) break;
    reference = stack[--stackSize];
  }
  return hit.triangle != NO_LIGHT;
}

bool closestHit(SceneData scene, vec3 origin, vec3 dir, float tMax, out Hit hit) {
  return traceRay(scene, origin, dir, tMax, false, hit);
}

bool occluded(SceneData scene, vec3 origin, vec3 dir, float tMax) {
  Hit hit;
  return traceRay(scene, origin, dir, tMax, true, hit);
}

// Whether anything blocks the segment between a surface point and another point: a point on an emitter,
// a VPL, a receiver, or (toNormal = 0) a point light in space. Both ends move off their surfaces by the
// robust offset above, each along its own normal toward the other end, so the segment can hit neither
// the surface it leaves nor the one it ends on, at any distance from the origin and at any scale. (A
// shadow ray shortened by a fixed fraction of its length instead hits the emitter it is aimed at once
// the origin offset, 256 ulps, outgrows that fraction: far from the origin, or in a small scene.)
// fromNormal must face the other end; toNormal may face either way.
bool segmentOccluded(SceneData scene, vec3 from, vec3 fromNormal, vec3 to, vec3 toNormal) {
  vec3 a = offsetRayOrigin(scene, from, fromNormal);
  vec3 b = offsetRayOrigin(scene, to, dot(toNormal, a - to) < 0.0 ? -toNormal : toNormal);
  vec3 d = b - a;
  float len = length(d);
  return len > 0.0 && occluded(scene, a, d / len, len);
}
#endif
