// The automatic plan: a pure function from a scene's facts (scene_features.h), the pilot's measurements
// (pilot.h) and the user's settings to the method and its settings, each decision with the reason it was
// taken. The options the user gave are followed where the plan decides (--light-model, --compensate,
// --visibility, ...) and override its settings field by field where it would not. `--method auto` (the
// default) runs it; `manylight explain SCENE` prints it.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "render/auto/pilot.h"
#include "render/settings/render_settings.h"
#include "scene/scene_features.h"

namespace manylight {

// Light counts from which row-column sampling beats rendering every light: the brute-force gather grows
// with pixels x lights, row-column sampling with rows x lights plus columns (docs/methods/mrcs.md:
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
// The path tracer for a small scene where a bounce keeps less than this share of the light: direct light
// is then nearly all of the image, and next-event estimation renders it without any virtual light.
constexpr double kDirectLitShare = 0.05;
constexpr uint64_t kSmallSceneTriangles = 1u << 16;
// The path tracer when its pilot predicts at most this relMSE in the time the many-light render would
// take (it then renders for that time): a scene it converges on quickly (a large light in a closed room)
// gains nothing from virtual lights' bias and fixed costs.
constexpr double kPathTracerEnoughRelMse = 0.01;
// The VSL gather's cost per pair over the VPL gather's (docs/methods/vsl.md: 52.0 / 29.3 s).
constexpr double kSphericalGatherCost = 1.8;
// Visibility: shadow maps while they move at most kShadowMapErrorShare of the pilot's energy, hybrid
// (rays where a map's footprint disagrees) up to kHybridErrorShare, shadow rays beyond (a camera in a
// closed room lit from outside: the maps' leak is all the light there is). The maps' error is a bias
// the candidates' check cannot see (every many-light candidate, the compensated ones too, sees through
// the same maps), so the maps are held to the bound the check holds image means to (candidates.h's
// kMeanBiasBound): on the corner light they move 1.2 % of the energy, and compensated point lights
// through them measured 0.987 of the same light sets through rays.
constexpr double kShadowMapErrorShare = kMeanBiasBound;
constexpr double kHybridErrorShare = 0.2;

// Running to --target-error, the path tracer's predicted samples are split into this many iterations:
// the progressive estimate needs kMinEstimateIterations before it can stop the render, and stops it
// within an iteration of the prediction.
constexpr uint32_t kTargetIterations = 8;

struct PlanDecision {
  std::string topic;   // "light model", "lights", "compensation", ...
  std::string choice;  // "spherical lights"
  std::string reason;  // "3 of 12 materials are glossy (roughness <= 0.3) and receive 40 % of ..."
  // The options the decision set, each with the plan's value ("--spp", "946"): where the user gave one
  // too, the user's value runs and the printed plan says so.
  std::vector<std::pair<std::string, std::string>> options = {};
};

struct AutoPlan {
  RenderSettings settings;  // what runs: the plan's method and settings, the user's options over them
  bool clampedPointLights = false;  // the light model is clamped VPLs: what the clamping pilot measures
  std::vector<PlanDecision> decisions;
  // The candidates the pilot measured (empty: not checked), the budget they were compared in and the one
  // the plan took.
  std::vector<CandidateEstimate> candidates;
  CandidateBudget candidateBudget;
  size_t chosenCandidate = 0;
};

// `pilot.ran` false: the decisions the analysis alone supports (any glossy material: spherical lights;
// no compensation).
AutoPlan planRender(const SceneFeatures& features, const PilotFacts& pilot, const RenderSettings& user);

// One line per decision ("light model: spherical lights, because ..."), each option of it the user
// overrode marked, then the settings that run as a command line ("render options: --method vsl ...":
// `running`, the plan's settings as its method resolves them, with the options of the groups `read`,
// which that method reads).
std::string describeAutoPlan(const AutoPlan& plan, const RenderSettings& running, const GroupsRead& read);

}  // namespace manylight
