// Lightcuts (Walter, Fernandez, Arbree, Bala, Donikian & Greenberg 2005) and stochastic lightcuts (Yuksel
// 2019), light selection stages of the many-light pipeline. Light tree, on the host (light_tree.h): a
// binary tree of clusters over the resident light set, each with one representative.
//
// Lightcuts' cuts (gather_cuts): every primary hit starts at the root and splits the cluster of the
// largest error bound until each cluster's bound is within --cut-error of the hit's estimate, or the cut
// holds --max-cut clusters; a cluster adds its representative's clamped contribution times weight_C /
// weight_rep, seen by a shadow ray. Not unbiased (each cluster's representative is fixed once), but
// within the bound: the layer "cut_bound" holds, per pixel, a bound on how far the gathered light lies
// from every light's.
//
// Stochastic lightcuts: a cut of --cut-size clusters chosen by the bounds alone, a light drawn in each
// by a walk down the tree (gather_cuts.comp), its contribution over its probability: unbiased with
// respect to the image of every light of the same light set.
#pragma once
#include <nlohmann/json.hpp>

#include "render/many_light/light_tree.h"
#include "render/many_light/many_light_frame.h"
#include "render/many_light/settings.h"

namespace manylight {

// The cuts as a plan resolves them.
struct LightCutConfig {
  bool stochastic = false;
  float cutError = 0.02f;   // lightcuts
  uint32_t maxCut = 1000;   // lightcuts: at most; stochastic: the cut's size
  uint32_t choiceSeed = 1;  // the tree's representatives, the stochastic draws
};

class LightCuts {
 public:
  // Reads the frame's light set back (resident and complete) and builds its tree. With causticsApart
  // the primary hits that leave caustic lights out start their cuts at the tree of the others.
  LightCuts(ManyLightFrame& frame, const LightCutConfig& settings, float clampValue, bool causticsApart);

  // Records the cuts of the hits in the group's slot `slot` (pixel sample `sample`: the stochastic
  // draws' stream), their light into the frame's VPL light and (lightcuts) their bounds into the layer.
  void gather(uint32_t slot, uint32_t sample);
  // The bound layer (fluxScale: the light set's, as the image's VPL light is scaled) and the stats.
  void addTo(RenderOutput& out, float fluxScale, uint32_t samplesPerPixel) const;

 private:
  void recordMode(uint32_t mode, VkDeviceAddress hits, uint32_t first, uint32_t count, uint32_t pass);

  ManyLightFrame& frame_;
  const LightCutConfig settings_;
  const float clamp_;
  const bool causticsApart_;
  LightTree tree_;
  double treeMs_ = 0;
  Buffer nodes_, cuts_, refining_, bound_;
  uint32_t pixelsPerTile_ = 0, sample_ = 0;
};

}  // namespace manylight
