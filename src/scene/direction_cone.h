// A cone of directions (pbrt-v4's DirectionCone): the bound on emitters' normals both light trees keep.
#pragma once
#include <glm/glm.hpp>

namespace manylight {

// Every direction within `angle` radians (at most pi) of `axis`; empty before any is added.
struct DirectionCone {
  glm::vec3 axis{0.0f, 0.0f, 1.0f};
  float angle = 0;
  bool empty = true;

  static DirectionCone around(glm::vec3 axis, float angle = 0.0f) { return DirectionCone{axis, angle, false}; }
};

// The smallest cone of this construction (pbrt-v4's Union) holding both.
DirectionCone unite(const DirectionCone& a, const DirectionCone& b);

}  // namespace manylight
