// The light tree of lightcuts (Walter et al. 2005), built on the host over a light set: a binary tree of
// clusters, each with the bounding box of its lights, a cone around their normals, the sums its error
// bound is made of (light_tree_types.h) and one representative light drawn in proportion to flux. Built
// top down: each node splits its lights at the best of 12 bins on each axis by the paper's cluster
// metric, weight x (diagonal^2 + scale^2 (1 - cos half-angle)^2), summed over the two sides.
#pragma once
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "shaders/many_light/light_tree_types.h"

namespace manylight {

// A light as the tree sees it.
struct TreeLight {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};  // shading normal: the emission lobe's
  glm::vec3 diffuseBound{0.0f};        // light_tree_types.h: diffuse_i, specular_i
  glm::vec3 specularBound{0.0f};
  glm::vec3 specularTail{0.0f};        // specular_i alpha_max^4
  glm::vec3 mirror{0.0f, 0.0f, 1.0f};  // the incident direction reflected about the normal
  float weight = 0;                    // flux r + g + b
  uint32_t index = 0;                  // in the light set
  uint32_t key = 0;                    // the light's own name (LightRecord.key): its representative draws
  bool caustic = false;                // on a caustic caster (LIGHT_KEY_CAUSTIC)
};

// What the BRDF of brdf.glsl bounds for a light record (light_tree_types.h): `specularLobe`, the scene
// has one (SCENE_FEATURE_SPECULAR_LOBE); `diffuseEmission`, lights emit through that lobe only.
TreeLight treeLight(const gpu::LightRecord& record, uint32_t index, bool specularLobe, bool diffuseEmission);

struct LightTree {
  std::vector<gpu::LightTreeNode> nodes;
  uint32_t root = gpu::LIGHT_TREE_LEAF;                // none: no light of any weight
  uint32_t rootWithoutCaustics = gpu::LIGHT_TREE_LEAF; // the lights on no caster, where they are apart
  uint32_t lightCount = 0;                             // lights in the tree (of weight > 0)
  uint32_t depth = 0;                                  // nodes on the longest root-to-leaf path
};

// The tree over `lights` (those of weight 0 are left out: they add nothing). With separateCaustics the
// root's two children are the trees of the caustic lights and of the others, so that a cut can start
// at the latter. `seed`: the representatives' draws, each a hash of the seed and the two candidates'
// keys, so that a tree that differs in one branch (rounding, when the scene moves) draws the same
// representatives in every other.
LightTree buildLightTree(std::vector<TreeLight> lights, bool separateCaustics, uint64_t seed);

}  // namespace manylight
