#include "render/auto/auto_plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace manylight {
namespace {

// What the user said, which the plan follows instead of deciding.
struct PlanRequest {
  uint32_t width = 512, height = 512;
  uint32_t samplesPerPixel = 1;  // primary hits per pixel of a many-light render
  uint32_t shadowMapSize = 32;
  bool visibilityGiven = false;
  bool lightModelGiven = false;  // virtual lights asked for
  LightModel lightModel = LightModel::Points;
  bool selectionGiven = false;
  LightSelection selection = LightSelection::All;
  uint32_t lights = 4096;
  bool compensate = false;  // --compensate given
  bool clampOff = false;    // --clamp off: nothing to compensate
  double compensationShare = 0.05;
};

PlanRequest requestOf(const RenderSettings& user) {
  const ManyLightSettings& m = user.manyLight;
  auto given = [&](const char* option) { return user.given.count(option) > 0; };  // by the name its group declares
  PlanRequest r;
  r.width = user.frame.width;
  r.height = user.frame.height;
  r.samplesPerPixel = user.frame.samplesPerPixel.value_or(1);
  r.shadowMapSize = m.shadowMaps.size;
  r.visibilityGiven = given(VisibilitySettings::kOption);
  r.lightModelGiven = given(LightModelSettings::kModelOption);
  r.lightModel = m.model.model;
  r.selectionGiven = given(LightSelectionSettings::kOption);
  r.selection = m.selection.selection;
  r.lights = m.lights.count;
  r.compensate = m.compensation.enabled;
  r.clampOff = m.clamp.clamp && m.clamp.clamp->mode == ClampMode::Off;
  r.compensationShare = user.autoPlan.compensationShare;
  return r;
}

std::string ofMaterials(uint32_t count, const SceneFeatures& f, const std::string& what) {
  return std::to_string(count) + " of " + std::to_string(f.materials) + " materials " + what;
}

std::string percent(double share) {
  char text[32];
  snprintf(text, sizeof text, "%.1f %%", 100 * share);
  return text;
}

struct Planner {
  const SceneFeatures& f;
  const PilotFacts& pilot;
  const RenderSettings& user;
  const PlanRequest request;
  AutoPlan plan;

  void decide(std::string topic, std::string choice, std::string reason,
              std::vector<std::pair<std::string, std::string>> options = {}) {
    plan.decisions.push_back({std::move(topic), std::move(choice), std::move(reason), std::move(options)});
  }

  // The plan's method: its preset over the user's settings (the fields the plan does not decide).
  void useMethod(Method method) {
    const RenderSettings preset = presetSettings(method);
    plan.settings.method = method;
    plan.settings.manyLight.model = preset.manyLight.model;
    plan.settings.manyLight.selection = preset.manyLight.selection;
  }

  // The path tracer instead of virtual lights: no light, no light-path vertex, or a small direct-lit scene.
  bool pathTracerSuffices() {
    std::string why;
    if (f.lights() == 0) why = "the scene has no light: nothing to deposit virtual lights from";
    else if (pilot.ran && pilot.paths.vertices == 0)
      why = "the pilot's light paths hit no surface: the light leaves the scene";
    else if (pilot.ran && pilot.paths.indirectToDirect < kDirectLitShare && f.triangles <= kSmallSceneTriangles)
      why = "a small scene (" + std::to_string(f.triangles) + " triangles) lit directly: a bounce keeps " +
            percent(pilot.paths.indirectToDirect) + " of the pilot's light (< " + percent(kDirectLitShare) + ")";
    if (why.empty()) return false;
    decide("method", "path tracer", why, {{"--method", "pt"}});
    useMethod(Method::PathTracer);
    pathTracerSamplesInTheBudget();
    return true;
  }

  // The samples a pixel the path tracer's candidate fits in the render's budget, where the pilot measured
  // it (decide_plan.cpp: budgetThePathTracer): the preset's count would leave most of that time unused.
  // To a target or a --time, the progressive render decides instead.
  void pathTracerSamplesInTheBudget() {
    if (pilot.candidateBudget.toTarget() || user.progressive.seconds) return;  // they run until it
    for (const CandidateEstimate& c : pilot.candidates) {
      if (c.settings.method != Method::PathTracer || !c.settings.frame.samplesPerPixel) continue;
      const uint32_t spp = *c.settings.frame.samplesPerPixel;
      char reason[160];
      snprintf(reason, sizeof reason, "what the path tracer's pilot predicts fits the render's %.1f s (relMSE %.2g)",
               predictedMs(c, pilot.candidateBudget) / 1000, predictedRelMse(c, pilot.candidateBudget));
      decide("samples", std::to_string(spp) + " spp", reason, {{"--spp", std::to_string(spp)}});
      plan.settings.frame.samplesPerPixel = spp;
      return;
    }
  }

  bool sphericalLights() {
    if (request.lightModelGiven) {
      const bool spherical = request.lightModel == LightModel::Spheres;
      decide("light model", spherical ? "spherical lights" : "point lights",
             std::string("--light-model ") + (spherical ? "vsl" : "vpl") + " given");
      return spherical;
    }
    const std::string glossyMaterials = ofMaterials(f.glossy, f, "are glossy (roughness <= 0.3)");
    if (pilot.ran) {
      const LightPathFacts& p = pilot.paths;
      const bool glossyEmitters = p.glossyLitShare >= kGlossyLightShare;
      const bool glossyReceivers = p.glossyPixelShare >= kGlossyPixelShare && p.glossyIndirectShare >= kGlossyIndirectShare;
      const std::string measured = glossyMaterials + ": they fill " + percent(p.glossyPixelShare) +
                                   " of the pilot's image, receive " + percent(p.glossyIndirectShare) +
                                   " of its indirect light and hold " + percent(p.glossyLitShare) + " of its light-path flux";
      if (glossyEmitters || glossyReceivers)
        decide("light model", "spherical lights",
               measured + ": " + (glossyEmitters ? "glossy VPLs" : "glossy receivers of VPLs") +
                   " would spike and clamping lose their light");
      else
        decide("light model", "point lights, clamped", measured + ": diffuse transport, which clamped VPLs render");
      return glossyEmitters || glossyReceivers;
    }
    // Without a pilot: any glossy or anisotropic material counts.
    const bool spherical = std::max(f.glossy, f.anisotropic) > 0;
    if (spherical)
      decide("light model", "spherical lights",
             glossyMaterials + " and " + ofMaterials(f.anisotropic, f, "anisotropic") +
                 " (no pilot): point lights would spike and clamping lose their light");
    else
      decide("light model", "point lights, clamped",
             "no material is glossy or anisotropic: diffuse transport, which clamped VPLs render with little loss");
    return spherical;
  }

  bool compensation() {
    if (request.clampOff) {
      decide("compensation", "none", "--clamp off: nothing is clamped");
      return false;
    }
    if (request.compensate) {
      decide("compensation", "on", "--compensate given");
      return true;
    }
    if (pilot.clampRemovedShare < 0) {
      decide("compensation", "none", "clamping's loss was not measured (no pilot)");
      return false;
    }
    const bool on = pilot.clampRemovedShare > request.compensationShare;
    char clamp[64];
    snprintf(clamp, sizeof clamp, "clamping at c = %g removes ", pilot.clamp);
    decide("compensation", on ? "on" : "none",
           clamp + percent(pilot.clampRemovedShare) + " of the pilot image's energy (" + (on ? "> " : "<= ") +
               percent(request.compensationShare) + (on ? "): compensation paths add it back" : ")"),
           on ? std::vector<std::pair<std::string, std::string>>{{"--compensate", ""}}
              : std::vector<std::pair<std::string, std::string>>{});
    return on;
  }

  // The many-light render's GPU time as the pilot's stage costs predict it.
  double manyLightMs(bool spherical) const {
    const VirtualLightCost& c = pilot.cost;
    const double lights = request.lights, texels = double(request.shadowMapSize) * request.shadowMapSize;
    const double samples = double(request.width) * request.height * request.samplesPerPixel;
    return c.mapMsPerLightTexel * lights * texels +
           c.gatherMsPerPair * lights * samples * (spherical ? kSphericalGatherCost : 1.0) + c.primaryMsPerPixel * samples;
  }

  // After the many-light plan: the path tracer instead where its pilot predicts a small error in the time
  // that plan would take.
  void pathTracerAtEqualTime(bool spherical) {
    if (!pilot.ran || pilot.pathTracer.msPerPixelSample <= 0 || request.lightModelGiven ||
        plan.settings.method == Method::RowColumn)
      return;
    const double ms = manyLightMs(spherical);
    const double spp = ms / (pilot.pathTracer.msPerPixelSample * request.width * request.height);
    const double predicted = pilot.pathTracer.relMsePerSample / std::max(spp, 1.0);
    char measured[160];
    snprintf(measured, sizeof measured, "the path tracer's pilot predicts relMSE %.2g at %.0f spp, the %.1f s (GPU) %s would take",
             predicted, spp, ms / 1000, spherical ? "spherical lights" : "the point lights");
    if (predicted > kPathTracerEnoughRelMse) {
      decide("method", methodName(plan.settings.method), measured + std::string(" (> ") + percent(kPathTracerEnoughRelMse) + ")");
      return;
    }
    const uint32_t samples = uint32_t(std::clamp(std::lround(spp), 1l, 65536l));
    decide("method", "path tracer, " + std::to_string(samples) + " spp",
           measured + std::string(" (<= ") + percent(kPathTracerEnoughRelMse) + "): virtual lights' bias would not pay",
           {{"--method", "pt"}, {"--spp", std::to_string(samples)}});
    useMethod(Method::PathTracer);
    plan.settings.frame.samplesPerPixel = samples;
  }

  void visibility() {
    if (request.visibilityGiven || pilot.shadowMapErrorShare < 0) return;
    const double share = pilot.shadowMapErrorShare;
    const std::string moved = "shadow maps move " + percent(share) + " of the pilot's VPL energy against shadow rays";
    if (share <= kShadowMapErrorShare) {
      decide("visibility", "shadow maps", moved + " (<= " + percent(kShadowMapErrorShare) + ")",
             {{"--visibility", "shadow-map"}});
      plan.settings.manyLight.visibility.mode = VplVisibility::ShadowMap;
      return;
    }
    const bool hybrid = share <= kHybridErrorShare;
    decide("visibility", hybrid ? "hybrid" : "shadow rays",
           moved + (hybrid ? " (<= " + percent(kHybridErrorShare) + "): rays where a map's footprint disagrees"
                           : " (> " + percent(kHybridErrorShare) + "): light leaks through the maps"),
           {{"--visibility", hybrid ? "hybrid" : "ray"}});
    plan.settings.manyLight.visibility.mode = hybrid ? VplVisibility::Hybrid : VplVisibility::Ray;
  }

  void shaders() {
    const uint32_t bits = sceneFeatureBits(f);
    const std::string out = describeFeatureBits(gpu::SCENE_FEATURES_ALL & ~bits);
    decide("shaders", "specialised to " + describeFeatureBits(bits),
           out == "none" ? "the scene uses every feature" : "no triangle of the scene uses " + out + ": compiled out");
  }

  // Row-column sampling where the lights are many and nothing the user gave rules it out.
  bool rowColumn() {
    if (request.selectionGiven) {
      const bool rows = request.selection == LightSelection::RowColumn;
      decide("lights", rows ? "row-column sampling" : "every light gathered",
             std::string("--light-selection ") + (rows ? "row-column" : "all") + " given");
      return rows;
    }
    if (request.lights < kRowColumnLights) {
      decide("lights", "every light gathered", std::to_string(request.lights) + " lights < " + std::to_string(kRowColumnLights));
      return false;
    }
    decide("lights", "row-column sampling",
           std::to_string(request.lights) + " lights >= " + std::to_string(kRowColumnLights) +
               ": clustering them from sampled rows costs far less than gathering every one",
           {{"--method", "mrcs"}});
    return true;
  }

  AutoPlan run() {
    if (request.selectionGiven &&
        (request.selection == LightSelection::Lightcuts || request.selection == LightSelection::StochasticLightcuts)) {
      const std::string name = lightSelectionName(request.selection);
      throw UsageError("--light-selection " + name + ": the automatic plan does not weigh lightcuts yet; run --method " + name);
    }
    shaders();
    if (!pathTracerSuffices()) planVirtualLights();
    overrideWithTheUsersOptions();
    timeLeftAfterThePilot();
    noiseTargetLeftByTheBias();
    return plan;
  }

  void planVirtualLights() {
    const bool spherical = sphericalLights();
    if (f.metallic > 0 && spherical)
      decide("emission", "whole BRDF lobe",
             ofMaterials(f.metallic, f, "are metallic") + ": diffuse-only emission would drop all their light");
    if (rowColumn()) {
      if (f.nearMirror > 0)
        decide("warning", "near-mirror receivers",
               ofMaterials(f.nearMirror, f, "are near-mirrors (roughness < 0.05)") +
                   ": row-column sampling leaves blotches on them (docs/methods/mrcs.md)");
      useMethod(Method::RowColumn);
      plan.settings.manyLight.model.model = spherical ? LightModel::Spheres : LightModel::Points;
    } else {
      useMethod(spherical ? Method::Vsl : Method::Vpl);
    }
    plan.clampedPointLights = !spherical && !request.clampOff;
    if (!spherical && compensation()) plan.settings.manyLight.compensation.enabled = true;
    visibility();
    if (pilot.candidates.empty()) pathTracerAtEqualTime(spherical);
    else chooseAmongCandidates();
  }

  // The candidate of least predicted error in the budget, or the fastest to its target (candidates.h), its
  // settings in the plan's place.
  void chooseAmongCandidates() {
    const CandidateBudget& budget = pilot.candidateBudget;
    const size_t chosen = chooseCandidate(pilot.candidates, budget);
    const CandidateEstimate& c = pilot.candidates[chosen];
    decide("method", c.name + rendersOf(c), reasonForCandidate(c), chosenOptions(c));
    plan.settings = c.settings;
    if (c.settings.method == Method::PathTracer) plan.settings.frame.samplesPerPixel = samplesPerIteration(c);
    if (!budget.toTarget() && rendersInBudget(c, budget) > 1 && !user.progressive.seconds)  // --time runs until it
      plan.settings.progressive.iterations = rendersInBudget(c, budget);
    useMethod(c.settings.method);  // the method's own light model: the path tracer's has none
    plan.clampedPointLights = c.settings.method != Method::PathTracer &&
                              c.settings.manyLight.model.model == LightModel::Points && !request.clampOff;
    plan.candidates = pilot.candidates;
    plan.candidateBudget = budget;
    plan.chosenCandidate = chosen;
  }

  std::string rendersOf(const CandidateEstimate& c) const {
    const uint32_t renders = rendersInBudget(c, pilot.candidateBudget);
    if (c.settings.method == Method::PathTracer)
      return pilot.candidateBudget.toTarget()
                 ? ", in iterations of " + std::to_string(samplesPerIteration(c)) + " spp until the target"
                 : "";
    if (renders <= 1) return "";
    return ", " + std::to_string(renders) + " renders averaged" + (pilot.candidateBudget.toTarget() ? " (predicted)" : "");
  }

  std::string reasonForCandidate(const CandidateEstimate& c) const {
    const CandidateBudget& budget = pilot.candidateBudget;
    const size_t within = std::count_if(pilot.candidates.begin(), pilot.candidates.end(), meanWithinBound);
    char eligible[160] = "";
    if (within < pilot.candidates.size() && within > 0)
      snprintf(eligible, sizeof eligible, " whose image mean the pilot shows within %.0f %% of an unbiased one's (%zu)",
               100 * kMeanBiasBound, within);
    else if (within == 0)
      snprintf(eligible, sizeof eligible, " (none's image mean shown within %.0f %% of an unbiased one's)",
               100 * kMeanBiasBound);
    char reason[400];
    if (budget.toTarget() && reachesTarget(c, budget))
      snprintf(reason, sizeof reason, "of the %zu candidates below%s it is predicted to reach relMSE %.3g soonest, in %.1f s",
               pilot.candidates.size(), eligible, budget.targetRelMse, predictedMs(c, budget) / 1000);
    else
      snprintf(reason, sizeof reason, "of the %zu candidates below%s %sit has the least predicted relMSE, %.3g in %.1f s",
               pilot.candidates.size(), eligible, budget.toTarget() ? "none is predicted to reach the target: " : "",
               predictedRelMse(c, budget), predictedMs(c, budget) / 1000);
    return reason;
  }

  std::vector<std::pair<std::string, std::string>> chosenOptions(const CandidateEstimate& c) const {
    std::vector<std::pair<std::string, std::string>> options = {{"--method", methodName(c.settings.method)}};
    if (c.settings.method == Method::PathTracer && c.settings.frame.samplesPerPixel)
      options.push_back({"--spp", std::to_string(samplesPerIteration(c))});
    if (c.settings.manyLight.compensation.enabled && !plan.settings.manyLight.compensation.enabled)
      options.push_back({"--compensate", ""});
    const uint32_t renders = rendersInBudget(c, pilot.candidateBudget);
    if (renders > 1 && !user.progressive.seconds && !pilot.candidateBudget.toTarget())
      options.push_back({"--iterations", std::to_string(renders)});
    return options;
  }

  // Running to a target, the path tracer's samples are split into iterations so that the progressive
  // estimate (which needs kMinEstimateIterations) can stop it near the predicted count.
  uint32_t samplesPerIteration(const CandidateEstimate& c) const {
    const uint32_t spp = c.settings.frame.samplesPerPixel.value_or(1);
    if (!pilot.candidateBudget.toTarget() || c.settings.method != Method::PathTracer) return spp;
    return std::max(1u, (spp + kTargetIterations - 1) / kTargetIterations);
  }

  // To a target, the render runs until its own estimate of its noise, which cannot see its bias, is below
  // what the chosen candidate's predicted bias leaves of it (the user's --target-error is the whole
  // image's error, as --time is the whole plan's time).
  void noiseTargetLeftByTheBias() {
    if (plan.candidates.empty() || !plan.candidateBudget.toTarget()) return;
    const CandidateEstimate& c = plan.candidates[plan.chosenCandidate];
    if (!(c.biasRelMse > 0)) return;
    const double target = plan.candidateBudget.targetRelMse, left = target - c.biasRelMse;
    const double noiseTarget = left > 0 ? left : target / 4;  // unreachable: its noise a quarter of it
    const std::string value = option_detail::formatNumber(std::round(noiseTarget * 1e6) / 1e6);
    plan.settings.progressive.targetRelMse = std::stod(value);
    char reason[200];
    snprintf(reason, sizeof reason,
             "its bias is predicted at relMSE %.3g of the %.3g asked for, and the render's estimate sees its noise only",
             c.biasRelMse, target);
    decide("target", "--target-error " + value + " for the render", reason);
  }

  // The user's --time is the whole plan's: the render gets what the pilot left of it.
  void timeLeftAfterThePilot() {
    if (!pilot.ran || !user.progressive.seconds) return;
    const double seconds = *user.progressive.seconds;
    const double left = std::max(0.01, std::round(timeLeftAfterPilotMs(seconds, pilot) / 10) / 100);  // to 10 ms
    plan.settings.progressive.seconds = left;
    char reason[160];
    snprintf(reason, sizeof reason, "the pilot took %.2f s of the %s s asked for", pilot.wallMs / 1000,
             option_detail::formatNumber(seconds).c_str());
    decide("time", "--time " + option_detail::formatNumber(left) + " for the render", reason);
  }

  // Options the user gave win over the plan's, field by field (--method aside: it asked for the plan).
  void overrideWithTheUsersOptions() {
    for (const Option<RenderSettings>& o : RenderSettings::options())
      if (o.name != RenderSettings::kMethodOption && user.given.count(o.name)) {
        const std::optional<std::string> value = o.format(user);
        if (value) o.parse(plan.settings, *value);
      }
  }
};

}  // namespace

AutoPlan planRender(const SceneFeatures& features, const PilotFacts& pilot, const RenderSettings& user) {
  AutoPlan start;
  start.settings = user;
  return Planner{features, pilot, user, requestOf(user), std::move(start)}.run();
}

std::string describeAutoPlan(const AutoPlan& plan, const RenderSettings& running, const GroupsRead& read) {
  std::string out;
  for (const PlanDecision& d : plan.decisions) {
    out += d.topic + ": " + d.choice + ", because " + d.reason;
    for (const auto& [option, planned] : d.options) {
      if (!plan.settings.given.count(option)) continue;
      for (const Option<RenderSettings>& o : RenderSettings::options())
        if (o.name == option && o.format(plan.settings) != std::optional<std::string>(planned))
          out += "; overridden: " + option + " " + o.format(plan.settings).value_or("") + " is yours (the plan's: " +
                 (planned.empty() ? option : planned) + ")";
    }
    out += "\n";
  }
  if (!plan.candidates.empty()) {
    out += "candidates (predicted for this render from the pilot; * the plan's):\n";
    out += describeCandidates(plan.candidates, plan.candidateBudget, plan.chosenCandidate);
  }
  return out + "render options: " + formatRenderArguments(running, read) + "\n";
}

}  // namespace manylight
