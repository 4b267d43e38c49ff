// Drawing a finite light through the emitter tree (emitter_tree_types.h): from the root, each step goes
// to a child in proportion to its importance at the shading point (pbrt-v4's LightBounds::Importance: the
// cluster's power over its squared distance, times the best cosines any of its lights can have toward the
// point and the point's normal toward it). An importance is 0 only where no light of the cluster can
// reach the point, so every light that could contribute keeps a chance and the estimate stays unbiased.
#ifndef EMITTER_TREE_GLSL
#define EMITTER_TREE_GLSL
#include "lib/common.glsl"
#include "lib/emitter_tree_types.h"

layout(buffer_reference, scalar) readonly buffer EmitterTreeNodes { EmitterTreeNode v[]; };
layout(buffer_reference, scalar) readonly buffer EmitterTrails { uvec2 v[]; };

// cos(max(0, a - b)) and sin(max(0, a - b)) from the angles' sines and cosines.
float cosSubClamped(float sinA, float cosA, float sinB, float cosB) { return cosA > cosB ? 1.0 : cosA * cosB + sinA * sinB; }
float sinSubClamped(float sinA, float cosA, float sinB, float cosB) { return cosA > cosB ? 0.0 : sinA * cosB - cosA * sinB; }
float sinFromCos(float c) { return sqrt(max(0.0, 1.0 - c * c)); }

// A point that light samples are drawn for: its geometric normal on the side light may come from, or
// on both sides (glass, which transmits).
struct LightReceiver {
  vec3 position;
  vec3 normal;
  bool twoSided;
};

// The importance of a node's lights at the receiver r. `minDistance2`: a floor on the squared distance,
// so that a point light at r gives a finite weight.
float emitterImportance(EmitterTreeNode node, LightReceiver r, float minDistance2) {
  vec3 p = r.position;
  vec3 center = 0.5 * (node.boundsMin + node.boundsMax);
  float radius2 = 0.25 * dot(node.boundsMax - node.boundsMin, node.boundsMax - node.boundsMin);
  vec3 d = p - center;
  float dist2 = dot(d, d);
  vec3 wi = dist2 > 0.0 ? d * inversesqrt(dist2) : -r.normal;  // from the cluster toward p
  // The angle the cluster's bounding sphere subtends at p: every direction from p if p is inside.
  float cosBound = dist2 > radius2 ? sqrt(max(0.0, 1.0 - radius2 / dist2)) : -1.0;
  float sinBound = sinFromCos(cosBound);
  // The least angle between a light's normal and the direction toward p.
  float cosW = dot(node.axis, wi);
  if ((node.flags & EMITTER_NODE_TWO_SIDED) != 0u) cosW = abs(cosW);
  float cosO = node.cosNormalSpread;
  float cosX = cosSubClamped(sinFromCos(cosW), cosW, sinFromCos(cosO), cosO);
  float sinX = sinSubClamped(sinFromCos(cosW), cosW, sinFromCos(cosO), cosO);
  float cosEmit = cosSubClamped(sinX, cosX, sinBound, cosBound);
  if (cosEmit <= node.cosEmission) return 0.0;
  // The least angle between p's normal and a direction toward the cluster: none of its light arrives
  // from below a one-sided receiver's horizon.
  float cosI = -dot(wi, r.normal);
  if (r.twoSided) cosI = abs(cosI);
  float cosReceive = cosSubClamped(sinFromCos(cosI), cosI, sinBound, cosBound);
  if (!(cosReceive > 0.0)) return 0.0;
  return max(0.0, node.power * cosEmit * cosReceive / max(dist2, max(radius2, minDistance2)));
}

// The distance floor of emitterImportance: far below any length the scene resolves.
float emitterMinDistance2(SceneData scene) {
  float floorLength = 1e-7 * scene.scale;
  return floorLength * floorLength;
}

bool isEmitterLeaf(EmitterTreeNode node) { return (node.flags & EMITTER_NODE_LEAF) != 0u; }

struct EmitterChoice {
  uint light;         // its index in the light list, NO_LIGHT where no light can reach p
  float probability;  // of the walk
};

// The walk from the root: at each node to a child in proportion to its importance, the first where
// u < its probability (u uniform in [0, 1), its unused part reused at each step), or, with byTrail, the
// child `trail` names. One walk for both, so that a light's probability of being drawn and the
// probability computed for it afterwards are the same to the bit.
EmitterChoice walkEmitterTree(SceneData scene, LightReceiver r, float u, bool byTrail, uvec2 trail) {
  EmitterTreeNodes nodes = EmitterTreeNodes(scene.emitterTree);
  float minDistance2 = emitterMinDistance2(scene);
  uint index = 0u;
  EmitterTreeNode node = nodes.v[0];
  if (isEmitterLeaf(node) && !(emitterImportance(node, r, minDistance2) > 0.0)) return EmitterChoice(NO_LIGHT, 0.0);
  float probability = 1.0;
  for (uint level = 0u; level < EMITTER_TREE_MAX_DEPTH && !isEmitterLeaf(node); ++level) {
    EmitterTreeNode first = nodes.v[index + 1u], second = nodes.v[node.child];
    float a = emitterImportance(first, r, minDistance2), b = emitterImportance(second, r, minDistance2);
    if (!(a + b > 0.0)) return EmitterChoice(NO_LIGHT, 0.0);
    float pFirst = a / (a + b);
    bool takeSecond = byTrail ? ((trail[level / 32u] >> (level % 32u)) & 1u) != 0u : !(u < pFirst);
    u = min(takeSecond ? (u - pFirst) / (1.0 - pFirst) : u / pFirst, 0.99999994);
    probability *= takeSecond ? 1.0 - pFirst : pFirst;
    index = takeSecond ? node.child : index + 1u;
    node = takeSecond ? second : first;
  }
  return EmitterChoice(node.child, probability);
}

// A light drawn by the walk, with u uniform in [0, 1).
EmitterChoice sampleEmitterTree(SceneData scene, LightReceiver r, float u) {
  return walkEmitterTree(scene, r, u, false, uvec2(0u));
}

// The probability with which sampleEmitterTree draws the light `lightIndex` for r: its trail's walk.
float emitterTreeProbability(SceneData scene, uint lightIndex, LightReceiver r) {
  return walkEmitterTree(scene, r, 0.0, true, EmitterTrails(scene.emitterTrails).v[lightIndex]).probability;
}
#endif
