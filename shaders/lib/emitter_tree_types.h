// The emitter tree of next-event estimation (pbrt-v4's BVH light sampler, Cycles' light tree): a binary
// tree over the scene's finite lights (emissive triangles, point and spot lights), each node with the box,
// power and orientation bounds of its lights, walked from the root toward a light in proportion to each
// child's importance seen from the shading point (emitter_tree.glsl).
#ifndef MANYLIGHT_EMITTER_TREE_TYPES_H
#define MANYLIGHT_EMITTER_TREE_TYPES_H

#include "lib/shared_prelude.h"

GPU_NAMESPACE_BEGIN

// Nodes are in depth-first order: an interior node's first child follows it, `child` is its second; a
// leaf's `child` is its light's index in the light list.
GPU_CONST EMITTER_NODE_LEAF = 1u;        // flags
GPU_CONST EMITTER_NODE_TWO_SIDED = 2u;   // some light emits on both sides of its normal
// A trail (SceneData.emitterTrails, one per light) holds a light's path from the root: bit d says which
// child (1: the second) the path takes at depth d, so a tree is at most this deep.
GPU_CONST EMITTER_TREE_MAX_DEPTH = 64u;

// The bounds of a cluster of emitters (pbrt-v4's LightBounds): every light lies in the box; every light's
// normal lies within acos(cosNormalSpread) of `axis`, and each emits only within acos(cosEmission) of its
// normal; `power` is the lights' summed selection probability (their estimated power's share).
struct EmitterTreeNode {
  vec3 boundsMin;
  float power;
  vec3 boundsMax;
  uint child;
  vec3 axis;
  float cosNormalSpread;  // -1: normals in every direction (point lights)
  float cosEmission;      // 0 (a hemisphere) for area lights; a spot light's cos(outer cone angle)
  uint flags;
  uvec2 pad;
};
GPU_SIZE(EmitterTreeNode, 64)

// Specialization constant id (outside the methods' range): next-event estimation chooses finite lights
// through the emitter tree instead of by power alone.
GPU_CONST SPEC_LIGHT_TREE = 30u;

GPU_NAMESPACE_END
#endif
