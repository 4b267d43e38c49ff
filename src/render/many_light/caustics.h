// The caustics stage (trace_caustics): the light of the paths light -> caster -> primary hit, where a
// caster is a near-mirror lobe (scene_types.h's CAUSTIC_MAX_ALPHA), by light tracing. Left to the VPLs,
// that light comes from the few VPLs a render deposits on a caster straight from the light: each lights
// the primary hits through its narrow lobe, a small, enormously bright spot per VPL (the corner-light
// scene's mirror box: one such spot was 90 % of its reference's error), and a compensation path finds
// the same light only when its light sample falls inside the lobe. Particles from the lights toward the
// casters sample the lobe instead and are splatted into the pixel that sees where they land. The gather
// leaves those VPLs out at primary hits (GatherConfig::causticsApart) and the compensation paths their
// light sample at a caster (CompensationPush::causticsApart), so every path is counted once and the sum
// keeps the method's own expectation (unbiased with compensation); the caustics themselves come in
// unclamped, since light tracing has no spike to clamp.
#pragma once
#include <string>

#include "render/many_light/many_light_frame.h"
#include "render/many_light/settings.h"

namespace manylight {

// "" where caustics are apart from the VPLs in this scene (light-traced, or left out), else why not.
std::string whyCausticsStayWithTheVpls(CausticMode mode, const SceneFeatures& scene);
inline bool causticsApart(CausticMode mode, const SceneFeatures& scene) {
  return whyCausticsStayWithTheVpls(mode, scene).empty();
}

class Caustics {
 public:
  // Particles per pixel and pixel sample: each costs at most three rays, and most end after the first
  // (they miss the casters) or the second (they land where the camera does not look).
  static constexpr uint32_t kParticlesPerPixel = 16;

  // directWeight: the direct light's pixel samples per gathering sample (CompensationPush's).
  Caustics(ManyLightFrame& frame, uint32_t seed, float directWeight = 1.0f);

  // trace_caustics for one pixel sample: its particles, splatted into the image's direct light.
  void trace(uint32_t sample);
  // The caustics alone, per pixel, as out.layers["caustics"], and what the particles did as
  // out.methodStats["caustics"].
  void addTo(RenderOutput& out) const;

 private:
  // Sized by the whole frame: a window's render traces the frame's particles, its own splats kept.
  uint32_t particlesPerSample() const { return uint32_t(frame_.film.framePixels()) * kParticlesPerPixel; }

  ManyLightFrame& frame_;
  const uint32_t seed_;
  const float directWeight_;
  glm::vec3 casterCenter_{0};
  float casterRadius_ = 0;
  uint32_t samplesTraced_ = 0;
  Buffer layer_;  // vec4 per pixel: the sum over the samples traced of each one's caustic estimate
};

// The caustics' stats where the stage does not run: why (out.methodStats["caustics"]).
void addCausticsNotTraced(RenderOutput& out, CausticMode mode, const SceneFeatures& scene);

}  // namespace manylight
