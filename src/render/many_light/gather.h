// The gather stage (gather_vpls): receivers sum the clamped contributions of a selection of lights, each
// times its entry's weight, seen through the visibility stage's maps or through shadow rays. Receivers are
// pixels' primary hits (into per-pixel sums) or compensation-path vertices (each adding its weight times
// its light into its pixel). Instant radiosity gathers every light with weight 1; compensation gathers the
// same lights into its receivers.
#pragma once
#include <string>

#include "render/many_light/settings.h"
#include "render/many_light/stage_context.h"
#include "render/many_light/visibility.h"

namespace manylight {

// How a gather models each light (shared with row-column sampling's rows).
struct LightModelConfig {
  bool diffuseEmission = false;  // lights emit through their Lambertian lobe only
  bool spherical = false;        // virtual spherical lights (each light's radius from the light set)
  uint32_t vslSamples = 1;       // VSL integral directions per sampling strategy (3 strategies)
  uint32_t seed = 1;             // of those directions
};

// The gather's specialization constants for a light model (gather_vpls, gather_rows).
void addLightModelConstants(const LightModelConfig& model, std::vector<SpecConstant>& constants);

struct GatherConfig {
  VplVisibility visibility = VplVisibility::ShadowMap;
  LightModelConfig model;
  float clampValue = 0;          // c of min{c, f_r G}; +inf: no clamping
  // Primary hits that cast no caustics leave out the lights that start one (LIGHT_KEY_CAUSTIC): the
  // Caustics stage adds that light (caustics.h). Compensation receivers gather every light.
  bool causticsApart = false;
};

// Where a gather adds its light.
struct GatherTarget {
  VkDeviceAddress receivers = 0;  // PrimaryHit[count], or with weightedReceivers Receiver[count]
  uint32_t count = 0;
  bool weightedReceivers = false;
  VkDeviceAddress indirect = 0;   // vec4 per pixel: clamped light (receivers: their weighted light)
  VkDeviceAddress removed = 0;    // vec4 per pixel: clamped-away light (receivers: their weighted light again)
  float nearRadius = 0;           // > 0: the pairs of row-column sampling's near field are left out (near_field.h)
};

class LightGather {
 public:
  // Lights per gather dispatch: each invocation loops over them (plus, with shadow rays, the traversal
  // loops), and llvmpipe allows 65535 loop iterations per invocation in total.
  static constexpr uint32_t kLightsPerDispatch = 64;

  LightGather(StageContext& stage, const GatherConfig& settings);
  const GatherConfig& config() const { return settings_; }

  // Records pass `passName`: every receiver of `target` gathers `selection`. With shadow-map visibility
  // `maps` holds the maps of the selection's entries (at most ShadowMaps::kBatch of them, map 0 = the
  // selection's first entry); one recorded piece per kLightsPerDispatch lights, so a wait can come between.
  void gather(const std::string& passName, const gpu::LightSelection& selection, const ShadowMaps* maps,
              const GatherTarget& target);

 private:
  StageContext& stage_;
  const GatherConfig settings_;
};

}  // namespace manylight
