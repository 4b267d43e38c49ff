// The automatic plan (issue 13): a pure function from a scene's facts (scene_features.h), the pilot's
// measurements (pilot.h) and the user's overrides to the many-light method and its settings, each decision
// with the reason it was taken. `--method auto` (the default) runs it; `manylight explain SCENE` prints it.
#pragma once
#include <string>
#include <vector>

#include "render/auto/pilot.h"
#include "scene/scene_features.h"

namespace manylight {

// Light counts from which row-column sampling beats rendering every light: the brute-force gather grows
// with pixels x lights, row-column sampling with rows x lights plus columns (README, row-column sampling:
// 11-23x at 100k lights).
constexpr uint32_t kRowColumnLights = 32768;
// Spherical lights where point lights would spike: glossy surfaces hold at least kGlossyLightShare of the
// pilot's light-path flux (they would emit it as glossy VPLs), or fill at least kGlossyPixelShare of its
// image and receive at least kGlossyIndirectShare of its indirect light (glossy receivers of VPLs).
// Below both the spikes and the light clamping takes from them are too little to pay the cone integrals
// (1.8x a VPL's gather).
constexpr double kGlossyLightShare = 0.02;
constexpr double kGlossyPixelShare = 0.02;
constexpr double kGlossyIndirectShare = 0.005;
// Compensation when the pilot says clamping removes more than this share of the image's energy.
constexpr double kDefaultCompensationShare = 0.05;
// The path tracer for a small scene where a bounce keeps less than this share of the light: direct light
// is then nearly all of the image, and next-event estimation renders it without any virtual light.
constexpr double kDirectLitShare = 0.05;
constexpr uint64_t kSmallSceneTriangles = 1u << 16;
// The path tracer when its pilot predicts at most this relMSE in the time the many-light render would
// take (it then renders for that time): a scene it converges on quickly (a large light in a closed room)
// gains nothing from virtual lights' bias and fixed costs.
constexpr double kPathTracerEnoughRelMse = 0.01;
// The VSL gather's cost per pair over the VPL gather's (README, virtual spherical lights: 52.0 / 29.3 s).
constexpr double kSphericalGatherCost = 1.8;
// Visibility: shadow maps while they move at most kShadowMapErrorShare of the pilot's energy, hybrid
// (rays where a map's footprint disagrees) up to kHybridErrorShare, shadow rays beyond (a camera in a
// closed room lit from outside: the maps' leak is all the light there is).
constexpr double kShadowMapErrorShare = 0.02;
constexpr double kHybridErrorShare = 0.2;

struct PlanDecision {
  std::string topic;   // "light model", "lights", "compensation", ...
  std::string choice;  // "spherical lights"
  std::string reason;  // "3 of 12 materials are glossy (roughness <= 0.3) and receive 40 % of ..."
};

// What the user said on the command line, which the plan follows instead of deciding.
struct PlanRequest {
  uint32_t width = 512, height = 512;
  uint32_t samplesPerPixel = 1;  // primary hits per pixel of a many-light render
  uint32_t shadowMapSize = 32;
  bool visibilityGiven = false;  // --visibility given
  bool methodGiven = false;      // --light-model given: virtual lights asked for
  uint32_t lights = 4096;
  std::string lightModel;  // "vpl" or "vsl" (--light-model); empty: decide
  bool compensate = false;  // --compensate given
  bool clampOff = false;    // --clamp off: nothing to compensate
  double compensationShare = kDefaultCompensationShare;
};

struct AutoPlan {
  std::string method;  // "vpl", "vsl", "mrcs", "pt"
  bool clampedPointLights = false;  // the light model is clamped VPLs: what the clamping pilot measures
  std::string args;    // render options: "--method vsl --lights 4096"
  std::vector<PlanDecision> decisions;
};

// `pilot.ran` false: the decisions the analysis alone supports (any glossy material: spherical lights;
// no compensation).
AutoPlan planRender(const SceneFeatures& features, const PilotFacts& pilot, const PlanRequest& request);

// One line per decision: "light model: spherical lights, because ..."
std::string describeAutoPlan(const AutoPlan& plan);

}  // namespace manylight
