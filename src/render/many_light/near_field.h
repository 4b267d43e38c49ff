// Row-column sampling's near field. Where a light is close to a receiver that faces it (a crease, a pixel
// beside a wall's lights, a glossy lobe), the matrix's column is unlike anything the rows saw: the rows, a
// tenth of the image away, see that light as one of hundreds alike, and its cluster's representative,
// landing there, is weighted by the whole cluster (single pixels at 100 times their value on the corner
// light: docs/methods/mrcs.md). Its near pairs -- closer than r, with a receiver factor f_r G above 1 / (pi r^2)
// (light_pair.glsl's isNearPair) -- are taken out of the matrix (the rows and the columns leave exactly those
// out) and gathered exactly instead, pair by pair with shadow rays (gather_near). r = kReach / sqrt(pi c):
// kReach times the distance below which clamping (c) bounds a white Lambertian receiver facing a light,
// so the far pairs' receiver factors are at most c / kReach^2. The image stays unbiased for the
// brute-force one (their near pairs differ only by shadow ray against shadow map: relMSE 1e-8).
// The host lists the candidates (every pixel and light closer than r, where a bound of the receiver
// factor does not rule the pair out) from a grid of the receivers.
#pragma once
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <vector>

#include "render/many_light/gather.h"
#include "render/many_light/many_light_frame.h"
#include "shaders/many_light/mrcs_types.h"

namespace manylight {

class NearField {
 public:
  static constexpr float kReach = 8.0f;
  // Candidate pairs at most (8 bytes each): past it the radius shrinks until they fit.
  static constexpr size_t kMaxCandidates = size_t(1) << 23;

  // The radius for clamp value c; 0 (no near field) where clamping is off.
  static float radius(float clampValue);

  // A light of the set, as the candidate search reads it.
  struct Light {
    glm::vec3 position, normal;  // its shading normal: the cosine that rules a point light's pairs out
    uint32_t index;              // in the light set
  };

  // Lists the candidates: the frame's primary hits in slot `slot` against `lights` (the whole set,
  // resident, as row-column sampling has read it back). Each pixel sample has its own near field.
  NearField(ManyLightFrame& frame, float clampValue, const GatherConfig& gather, const std::vector<Light>& lights,
            uint32_t slot);

  float radiusUsed() const { return radius_; }
  // Records gather_near: the near pairs' light into the frame's VPL light.
  void gather();
  // Its radius, candidates and near pairs, into the method's stats: added to those of the samples'
  // near fields before it (the radius: the least of theirs).
  void addTo(nlohmann::json& stats) const;

 private:
  ManyLightFrame& frame_;
  const GatherConfig gather_;
  const uint32_t slot_;
  float radius_ = 0;
  std::vector<gpu::NearCandidate> candidates_;
};

}  // namespace manylight
