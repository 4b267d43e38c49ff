// BVH traversal for closest hits and any-hit shadow rays. No ray queries on lavapipe, so this is ours.
// Each step fetches one node holding both children's quantized boxes (scene_types.h: BvhNode), tests
// both, and goes to the nearer child first; a fixed stack (the builder bounds the tree depth); slab tests
// against a precomputed inverse direction, so there is no division in the loop.
#ifndef BVH_GLSL
#define BVH_GLSL
#include "lib/common.glsl"
#include "lib/alpha.glsl"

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

// A ray as the slab test wants it. Along an axis it does not move (a direction component of 0, or too
// small to invert) a slab holds the whole ray or none of it: 1/0 would give 0 * inf = NaN for an origin on
// the slab's plane, and a tiny stand-in for 0 would give a slab [-huge, 0] there, missing boxes the ray
// grazes (an axis-parallel ray along a wall's edge).
struct SlabRay {
  vec3 origin;
  vec3 invDir;             // 0 on a parallel axis
  vec3 originTimesInvDir;
  bvec3 parallel;
};

SlabRay makeSlabRay(vec3 origin, vec3 dir) {
  bvec3 parallel = lessThan(abs(dir), vec3(1e-30));
  vec3 invDir = mix(1.0 / dir, vec3(0.0), parallel);
  return SlabRay(origin, invDir, origin * invDir, parallel);
}

// Entry distance into the box, or INF when the ray misses it within [0, tMax].
float intersectBox(vec3 boundsMin, vec3 boundsMax, SlabRay ray, float tMax) {
  vec3 t0 = fma(boundsMin, ray.invDir, -ray.originTimesInvDir);
  vec3 t1 = fma(boundsMax, ray.invDir, -ray.originTimesInvDir);
  bvec3 outside = bvec3(uvec3(lessThan(ray.origin, boundsMin)) | uvec3(greaterThan(ray.origin, boundsMax)));
  vec3 tNear = mix(min(t0, t1), mix(vec3(-INF), vec3(INF), outside), ray.parallel);
  vec3 tFar = mix(max(t0, t1), vec3(INF), ray.parallel);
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

// The nodes and triangles are read as texel buffers (set 0, bindings 0 and 1; the shading data follow in
// scene_texels.glsl; vulkan_context.h: kSceneTexelFormats): lavapipe fetches a texel with vector loads,
// where its buffer loads go a 32-bit word at a time, lane by lane, with a branch each (that way one node
// cost more than the rest of a traversal step). On a GPU a texel fetch is as
// good a way to read them as any.
layout(set = 0, binding = 0) uniform usamplerBuffer bvhNodeTexels;   // RGBA32UI: two texels a node
layout(set = 0, binding = 1) uniform usamplerBuffer triangleTexels;  // RGBA32UI: three texels a triangle

BvhNode fetchNode(uint index) {
  uvec4 a = texelFetch(bvhNodeTexels, int(2u * index));
  uvec4 b = texelFetch(bvhNodeTexels, int(2u * index + 1u));
  return BvhNode(uintBitsToFloat(a.xyz), a.w, b.xyz, b.w);
}

TriangleGeometry fetchTriangle(uint index) {
  int base = int(3u * index);
  uvec4 a = texelFetch(triangleTexels, base), b = texelFetch(triangleTexels, base + 1), c = texelFetch(triangleTexels, base + 2);
  return TriangleGeometry(uintBitsToFloat(a.xyz), uintBitsToFloat(uvec3(a.w, b.xy)), uintBitsToFloat(uvec3(b.zw, c.x)), c.y, uvec2(0u));
}

// The traversal's reference to child 0 or 1 of node `index` (scene_types.h: BvhNode), as the host's
// childReference.
uint childReference(BvhNode node, uint index, uint child) {
  uint kind0 = (node.grid >> 24u) & 15u;
  uint kind = child == 0u ? kind0 : node.grid >> 28u;
  if (kind == BVH_CHILD_INTERIOR) return child == 0u || kind0 != BVH_CHILD_INTERIOR ? index + 1u : node.childWord;
  uint first = child == 1u && kind0 != BVH_CHILD_INTERIOR ? node.childWord + kind0 : node.childWord;
  uint count = kind == BVH_CHILD_EMPTY_LEAF ? 0u : kind;
  return BVH_LEAF | (count << BVH_LEAF_COUNT_SHIFT) | (first & BVH_LEAF_FIRST_MASK);
}

// Both children's boxes of a node, decoded from its grid: origin + q * step, exact but for one rounding
// (step is a power of two), as the host's decodeChildBox; rounded outward by the builder.
void decodeChildBoxes(BvhNode node, out vec3 lo0, out vec3 hi0, out vec3 lo1, out vec3 hi1) {
  vec3 step = uintBitsToFloat(((uvec3(node.grid) >> uvec3(0u, 8u, 16u)) & 0xffu) << 23u);
  uvec3 q = node.quantizedBounds;
  lo0 = node.origin + vec3(q & 0xffu) * step;
  hi0 = node.origin + vec3((q >> 8u) & 0xffu) * step;
  lo1 = node.origin + vec3((q >> 16u) & 0xffu) * step;
  hi1 = node.origin + vec3(q >> 24u) * step;
}

// Closest hit in (0, tMax) or, with anyHit, the first hit found. Returns whether anything was hit.
bool traceRay(SceneData scene, vec3 origin, vec3 dir, float tMax, bool anyHit, out Hit hit) {
  SlabRay slabRay = makeSlabRay(origin, dir);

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
        countFlops(FLOPS_BVH_TRIANGLE);
        TriangleGeometry tri = fetchTriangle(i);
        if (intersectTriangle(tri, origin, dir, hit.t, t, uv)) {
          if (sceneHas(SCENE_FEATURE_ALPHA) && (tri.flags & TRIANGLE_ALPHA_TESTED) != 0u && cutOut(scene, i, uv)) continue;
          hit.t = t;
          hit.triangle = i;
          hit.barycentric = uv;
          if (anyHit) return true;
        }
      }
    } else {
      countFlops(FLOPS_BVH_NODE);
      BvhNode node = fetchNode(reference);
      vec3 lo0, hi0, lo1, hi1;
      decodeChildBoxes(node, lo0, hi0, lo1, hi1);
      float tNear = intersectBox(lo0, hi0, slabRay, hit.t);
      float tFar = intersectBox(lo1, hi1, slabRay, hit.t);
      uint near = childReference(node, reference, 0u);
      uint far = childReference(node, reference, 1u);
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
