#include "scene/direction_cone.h"

#include <algorithm>
#include <cmath>

namespace manylight {

namespace {
constexpr float kPi = 3.14159265358979323846f;
float angleBetween(glm::vec3 a, glm::vec3 b) { return std::acos(std::clamp(glm::dot(a, b), -1.0f, 1.0f)); }
}  // namespace

DirectionCone unite(const DirectionCone& a, const DirectionCone& b) {
  if (a.empty) return b;
  if (b.empty) return a;
  const float between = angleBetween(a.axis, b.axis);
  if (std::min(between + b.angle, kPi) <= a.angle) return a;
  if (std::min(between + a.angle, kPi) <= b.angle) return b;
  const float half = 0.5f * (a.angle + between + b.angle);
  if (half >= kPi) return DirectionCone::around(a.axis, kPi);
  // Rotate a's axis toward b's by half - a.angle, in their plane.
  const glm::vec3 across = b.axis - a.axis * glm::dot(a.axis, b.axis);
  const float length = glm::length(across);
  if (length < 1e-6f) {  // no plane between the axes: the same axis within rounding, or opposite ones
    if (glm::dot(a.axis, b.axis) < 0.0f) return DirectionCone::around(a.axis, kPi);
    return DirectionCone::around(a.axis, std::min(std::max(a.angle, b.angle) + between, kPi));
  }
  const float turn = half - a.angle;
  return DirectionCone::around(glm::normalize(a.axis * std::cos(turn) + (across / length) * std::sin(turn)), half);
}

}  // namespace manylight
