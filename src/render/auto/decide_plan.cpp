#include "render/auto/decide_plan.h"

#include <algorithm>
#include <cmath>

#include "render/many_light/pipeline.h"

namespace manylight {
namespace {

// The c the planned point lights would be clamped at: the user's, or the automatic one for their count.
float plannedClamp(const RenderSettings& user, const GpuScene& scene) {
  FrameSettings frame = user.frame;
  frame.samplesPerPixel.reset();  // the path tracer's, perhaps: not what a clamp depends on
  ManyLightSettings points = user.manyLight;
  points.model.model = LightModel::Points;
  points.selection.selection = LightSelection::All;
  GroupsRead read;
  return clampValue(planManyLight(frame, SettingsView(points, read), scene.features, user.iteration), scene.summary);
}

// The options that make a many-light candidate of its preset, for the candidates' table.
std::string candidateName(const RenderSettings& s) {
  std::string name = std::string("--method ") + methodName(s.method);
  if (s.manyLight.compensation.enabled) name += " --compensate";
  if (!s.manyLight.nearMirrors.through) name += std::string(" ") + NearMirrorSettings::kOption + " gather";
  if (s.manyLight.caustics.mode == CausticMode::Vpls) name += std::string(" ") + CausticsSettings::kOption + " vpls";
  if (s.manyLight.visibility.mode != VisibilitySettings{}.mode)
    name += std::string(" ") + VisibilitySettings::kOption + " " +
            VisibilitySettings::options().front().format(s.manyLight.visibility).value_or("");
  return name;
}

// A many-light candidate: its pilot renders (kept for the bias check) and its noise and time.
struct MeasuredCandidate {
  CandidateEstimate estimate;
  CandidatePilot pilot;
};

MeasuredCandidate manyLightCandidate(const RenderSettings& settings, bool unbiased, VulkanContext& ctx,
                                     PipelineLibrary& pipelines, GpuScene& scene, PilotFacts& pilot) {
  MeasuredCandidate m;
  m.estimate.name = candidateName(settings);
  m.estimate.settings = settings;
  m.estimate.unbiased = unbiased;
  m.estimate.noiseAllowance = kLightSetNoiseAllowance;
  m.pilot = measureCandidate(ctx, pipelines, scene, settings, pilot);
  m.estimate.renderMs = m.pilot.renderMs;
  return m;
}

// The path tracer in the budget: as many samples a pixel as its pilot says fit in its time, or as reach
// its target.
CandidateEstimate pathTracerCandidate(const RenderSettings& planned, const PilotFacts& pilot,
                                      const CandidateBudget& budget) {
  CandidateEstimate c;
  c.settings = planned;
  c.settings.method = Method::PathTracer;
  const double pixels = double(planned.frame.width) * planned.frame.height;
  const double msPerRender = pilot.pathTracer.msPerPixelSample * pixels;
  const double fit = budget.toTarget() ? std::ceil(pilot.pathTracer.relMsePerSample / budget.targetRelMse)
                                       : std::floor(budget.ms / std::max(msPerRender, 1e-9));
  const uint32_t spp = std::isfinite(fit) ? uint32_t(std::clamp(fit, 1.0, 65536.0)) : 1u;
  c.settings.frame.samplesPerPixel = spp;
  c.name = "--method pt --spp " + std::to_string(spp);
  c.unbiased = true;
  c.renderMs = msPerRender * spp;
  c.varianceRelMse = pilot.pathTracer.relMsePerSample / spp;
  return c;
}

// The plan's many-light settings with point lights, clamped and compensated: unbiased in expectation.
RenderSettings compensatedPointLights(const RenderSettings& planned, bool clampGiven) {
  RenderSettings s = planned;
  s.method = Method::Vpl;
  s.manyLight.model = presetSettings(Method::Vpl).manyLight.model;
  if (!clampGiven) s.manyLight.clamp.clamp.reset();  // automatic, where spheres had none
  s.manyLight.compensation.enabled = true;
  return s;
}

// The check runs where the analysis picked virtual lights gathered in full (row-column sampling's pilot
// at its light counts would cost as much as the render).
bool checkable(const AutoPlan& planned) {
  return planned.settings.method == Method::Vpl || planned.settings.method == Method::Vsl;
}

// The many-light candidates: the analysis' settings, and compensated point lights unless those are
// them or the user ruled them out (spheres asked for, --clamp off).
std::vector<MeasuredCandidate> measureManyLightCandidates(const RenderSettings& h, const RenderSettings& user,
                                                          VulkanContext& ctx, PipelineLibrary& pipelines,
                                                          GpuScene& scene, PilotFacts& pilot) {
  auto given = [&](const char* option) { return user.given.count(option) > 0; };
  const bool hCompensated = h.manyLight.model.model == LightModel::Points && h.manyLight.compensation.enabled;
  std::vector<MeasuredCandidate> measured;
  measured.push_back(manyLightCandidate(h, hCompensated, ctx, pipelines, scene, pilot));
  const bool clampOff = h.manyLight.clamp.clamp && h.manyLight.clamp.clamp->mode == ClampMode::Off;
  const bool spheresAsked = given(LightModelSettings::kModelOption) && h.manyLight.model.model == LightModel::Spheres;
  if (!hCompensated && !clampOff && !spheresAsked) {
    const RenderSettings compensated = compensatedPointLights(h, given(ClampSettings::kOption));
    measured.push_back(manyLightCandidate(compensated, true, ctx, pipelines, scene, pilot));
  }
  // Near mirrors, where the scene has them: gathered on the mirror with their caustics carried by the
  // VPLs, against followed through one sampled reflection with light-traced caustics (the defaults),
  // whose single reflection a pixel and sparse splats can speckle more than the first's bias costs.
  const bool mirrorsGiven = given(NearMirrorSettings::kOption) || given(CausticsSettings::kOption);
  if (scene.features.causticCasterTriangles > 0 && !mirrorsGiven && h.manyLight.nearMirrors.through) {
    RenderSettings gathered = h;
    gathered.manyLight.nearMirrors.through = false;
    gathered.manyLight.caustics.mode = CausticMode::Vpls;
    measured.push_back(manyLightCandidate(gathered, false, ctx, pipelines, scene, pilot));
  }
  return measured;
}

// The unbiased pilot renders (pairs of independent images): the path tracer's, then compensated VPLs'.
std::vector<const Image*> unbiasedPairs(const PilotFacts& pilot, const std::vector<MeasuredCandidate>& measured) {
  std::vector<const Image*> pairs = {pilot.pathTracer.images};
  for (const MeasuredCandidate& m : measured)
    if (m.estimate.unbiased) pairs.push_back(m.pilot.images);
  return pairs;
}

// What a render's noise is measured against, per pixel: the median of its own two halves' mean and the
// other unbiased pilot images (independent of its spikes: one image's spike does not move a median), or,
// where that is less, the lesser of its own two halves (where both agree, as the path tracer's many
// samples do on the edge of a light that the others' one sample a pixel happens to miss, a difference
// there is not made to look huge; where one half holds a spike, the other is what it is measured
// against). Not twice the lesser: against a 4096-spp path tracer's image of the concert hall as the
// scale, four compensated renders read one render's relMSE as 0.039-0.082 (six sets); against twice
// the lesser as 0.034-0.089, a spike in one half lifting its own scale (the lesser itself: 0.039-0.104).
Image noiseScale(const Image* own, const std::vector<const Image*>& unbiased) {
  const Image ownMean = meanImage(own[0], own[1]);
  std::vector<const Image*> values = {&ownMean};
  for (const Image* pair : unbiased)
    if (pair != own) {
      values.push_back(&pair[0]);
      values.push_back(&pair[1]);
    }
  Image scale = medianImage(values);
  for (size_t i = 0; i < scale.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float lesser = std::max(0.0f, std::min(own[0].pixels[i][c], own[1].pixels[i][c]));
      scale.pixels[i][c] = std::max(scale.pixels[i][c], lesser);
    }
  return scale;
}

// The bias is measured against the unbiased pilot whose image mean is the least noisy: a firefly in the
// path tracer's few samples would hide every bias that compensated VPLs can show, and the other way round.
const Image* biasReference(const std::vector<const Image*>& unbiased) {
  return *std::min_element(unbiased.begin(), unbiased.end(),
                           [](const Image* a, const Image* b) { return relativeMeanError(a[0], a[1]) < relativeMeanError(b[0], b[1]); });
}

// Two many-light candidates whose pilot renders share their light sets and pixel seeds (each pilot render
// i of both has the seed iterationSeed(seed, i); spheres and points are made of the same light paths).
bool sameLightSet(const RenderSettings& a, const RenderSettings& b) {
  return a.manyLight.lights.count == b.manyLight.lights.count && a.frame.seed == b.frame.seed &&
         a.frame.samplesPerPixel == b.frame.samplesPerPixel;
}

// An unbiased candidate of the same light set as m (compensated point lights), if one was measured.
const MeasuredCandidate* pairedReference(const MeasuredCandidate& m, const std::vector<MeasuredCandidate>& measured) {
  for (const MeasuredCandidate& r : measured)
    if (&r != &m && r.estimate.unbiased && sameLightSet(r.estimate.settings, m.estimate.settings)) return &r;
  return nullptr;
}

// The name of the candidate whose pilot renders `images` are, for the table's mean ratios.
std::string nameOfPilot(const Image* images, const PilotFacts& pilot, const std::vector<MeasuredCandidate>& measured) {
  if (images == pilot.pathTracer.images) return "the path tracer's pilot";
  for (const MeasuredCandidate& m : measured)
    if (images == m.pilot.images) return m.estimate.name;
  return "an unbiased pilot";
}

// The render's time: what is left of the user's --time after the pilot, or, where none was given, one
// render of the analysis' settings (where it was measured: the first candidate) but at least kRenderTimePerPilotTime times the pilot's, so that the
// pilot never takes most of the plan's time (at 64x48 it is several renders' worth).
// With --target-error and no --time, the candidates are compared by the time they take to reach it.
CandidateBudget renderBudget(const RenderSettings& user, const PilotFacts& pilot) {
  if (user.progressive.seconds) return timeLeftAfterPilotMs(*user.progressive.seconds, pilot);
  const double analysedMs = pilot.candidates.empty() ? 0.0 : pilot.candidates.front().renderMs;
  const double ms = std::max(analysedMs, kRenderTimePerPilotTime * pilot.wallMs);
  return {ms, user.progressive.targetRelMse.value_or(0.0)};
}

// Where the analysis already settles on the path tracer (nothing to check it against), it is still the
// candidate sized to the render's budget, so that the plan renders the samples that budget holds.
void budgetThePathTracer(const AutoPlan& analysed, const RenderSettings& user, PilotFacts& pilot) {
  if (analysed.settings.method != Method::PathTracer || !(pilot.pathTracer.msPerPixelSample > 0)) return;
  pilot.candidateBudget = renderBudget(user, pilot);
  pilot.candidates.push_back(pathTracerCandidate(analysed.settings, pilot, pilot.candidateBudget));
}

void measureCandidates(const AutoPlan& planned, const RenderSettings& user, VulkanContext& ctx,
                       PipelineLibrary& pipelines, GpuScene& scene, PilotFacts& pilot) {
  const RenderSettings& h = planned.settings;
  std::vector<MeasuredCandidate> measured = measureManyLightCandidates(h, user, ctx, pipelines, scene, pilot);
  const std::vector<const Image*> unbiased = unbiasedPairs(pilot, measured);
  const Image* reference = biasReference(unbiased);
  for (MeasuredCandidate& m : measured) {
    const Image* own = m.pilot.images;
    const Image scale = noiseScale(own, unbiased);
    std::vector<const Image*> renders;
    for (const Image& r : m.pilot.renders) renders.push_back(&r);
    m.estimate.varianceRelMse = oneRenderRelMse(renders, scale);
    const MeasuredCandidate* paired = m.estimate.unbiased ? nullptr : pairedReference(m, measured);
    if (paired) {
      estimatePairedBias(m.estimate, own[0], own[1], paired->pilot.images[0], paired->pilot.images[1], scale);
      m.estimate.meanRatioOf = paired->estimate.name + "'s renders of the same lights";
    } else if (own != reference) {
      estimateBias(m.estimate, own[0], own[1], reference[0], reference[1]);
      m.estimate.meanRatioOf = nameOfPilot(reference, pilot, measured);
    }
    pilot.candidates.push_back(m.estimate);
  }
  pilot.candidateBudget = renderBudget(user, pilot);

  const bool virtualLightsAsked =
      user.given.count(LightModelSettings::kModelOption) || user.given.count(LightSelectionSettings::kOption);
  if (virtualLightsAsked || !(pilot.pathTracer.msPerPixelSample > 0)) return;
  const Image* own = pilot.pathTracer.images;
  PilotFacts scaled = pilot;  // the path tracer's noise, against the others where there are any
  if (unbiased.size() > 1)
    scaled.pathTracer.relMsePerSample = oneRenderRelMse({&own[0], &own[1]}, noiseScale(own, unbiased)) * kPathTracerPilotSpp;
  CandidateEstimate pt = pathTracerCandidate(h, scaled, pilot.candidateBudget);
  if (own != reference) {
    estimateBias(pt, own[0], own[1], reference[0], reference[1]);
    pt.meanRatioOf = nameOfPilot(reference, pilot, measured);
  }
  pilot.candidates.push_back(pt);
}

}  // namespace

nlohmann::json candidatesJson(const AutoPlan& plan) {
  nlohmann::json rows = nlohmann::json::array();
  for (size_t i = 0; i < plan.candidates.size(); ++i) {
    const CandidateEstimate& c = plan.candidates[i];
    rows.push_back({{"name", c.name},
                    {"chosen", i == plan.chosenCandidate},
                    {"unbiased", c.unbiased},
                    {"predicted_rel_mse", predictedRelMse(c, plan.candidateBudget)},
                    {"bias_rel_mse", c.biasRelMse},
                    {"variance_rel_mse_one_render", c.varianceRelMse},
                    {"noise_allowance", c.noiseAllowance},
                    {"renders", rendersInBudget(c, plan.candidateBudget)},
                    {"mean_ratio", c.meanRatio},
                    {"mean_ratio_error", c.meanRatioError},
                    {"mean_ratio_of", c.meanRatioOf},
                    {"predicted_ms", predictedMs(c, plan.candidateBudget)}});
  }
  return {{"budget_ms", plan.candidateBudget.ms},
          {"target_rel_mse", plan.candidateBudget.toTarget() ? nlohmann::json(plan.candidateBudget.targetRelMse) : nlohmann::json(nullptr)},
          {"candidates", rows}};
}

nlohmann::json pilotJson(const PilotFacts& pilot) {
  if (!pilot.ran) return nullptr;
  auto measuredOrNull = [](double share) { return share < 0 ? nlohmann::json(nullptr) : nlohmann::json(share); };
  return {{"vertices", pilot.paths.vertices},
          {"glossy_indirect_share", pilot.paths.glossyIndirectShare},
          {"glossy_lit_share", pilot.paths.glossyLitShare},
          {"indirect_to_direct", pilot.paths.indirectToDirect},
          {"glossy_pixel_share", pilot.paths.glossyPixelShare},
          {"path_tracer_rel_mse_per_sample", pilot.pathTracer.relMsePerSample},
          {"path_tracer_ms_per_pixel_sample", pilot.pathTracer.msPerPixelSample},
          {"shadow_map_error_share", measuredOrNull(pilot.shadowMapErrorShare)},
          {"clamp_removed_share", measuredOrNull(pilot.clampRemovedShare)},
          {"wall_ms", pilot.wallMs}};
}

nlohmann::json decisionsJson(const AutoPlan& plan) {
  nlohmann::json lines = nlohmann::json::array();
  for (const PlanDecision& d : plan.decisions) lines.push_back(d.topic + ": " + d.choice + ", because " + d.reason);
  return lines;
}

AutoPlan decidePlan(const RenderSettings& user, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                    PilotFacts& pilot) {
  const uint32_t lights = user.autoPlan.pilotLights, seed = user.frame.seed;
  const uint32_t width = user.frame.width, height = user.frame.height;
  if (lights == 0 || scene.features.lights() == 0)
    return planRender(scene.features, pilot, user);
  pilot.ran = true;
  pilot.paths = measureTransport(ctx, pipelines, scene, lights, width, height, seed, pilot);
  AutoPlan plan = planRender(scene.features, pilot, user);
  if (pilot.paths.vertices == 0) return plan;
  // Clamping is measured at the render's clamp where the plan clamps point lights, else unclamped.
  const float clamp = plan.clampedPointLights ? plannedClamp(user, scene) : INFINITY;
  measureVirtualLights(ctx, pipelines, scene, lights, clamp, user.manyLight.shadowMaps.size, width, height, seed, pilot);
  if (!plan.clampedPointLights) pilot.clampRemovedShare = -1;  // not what the render would clamp
  pilot.pathTracer = measurePathTracer(ctx, pipelines, scene, width, height, seed, user.pathTracer.lightSampler, pilot);
  // The analysis' virtual-light plan (the path tracer left out: it is a candidate beside it), then
  // the check of every candidate's error.
  PilotFacts withoutPathTracer = pilot;
  withoutPathTracer.pathTracer.msPerPixelSample = 0;
  const AutoPlan analysed = planRender(scene.features, withoutPathTracer, user);
  if (!checkable(analysed)) {
    budgetThePathTracer(analysed, user, pilot);
    return planRender(scene.features, pilot, user);
  }
  measureCandidates(analysed, user, ctx, pipelines, scene, pilot);
  return planRender(scene.features, pilot, user);
}

}  // namespace manylight
