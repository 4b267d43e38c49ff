#include "render/many_light/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "gpu/stopwatch.h"
#include "render/many_light/caustics.h"
#include "render/many_light/compensation.h"
#include "render/many_light/light_cuts.h"
#include "render/many_light/many_light_frame.h"
#include "render/many_light/near_field.h"
#include "render/many_light/row_column.h"
#include "render/many_light/sphere_radii.h"
#include "render/progressive.h"
#include "render/render_common.h"

namespace manylight {

const char* stageName(Stage stage) {
  switch (stage) {
    case Stage::PrimaryHits: return "primary hits";
    case Stage::CompensationPaths: return "compensation paths";
    case Stage::CausticPaths: return "caustic paths";
    case Stage::LightSet: return "light set";
    case Stage::SphereRadii: return "sphere radii";
    case Stage::NearField: return "near field";
    case Stage::Rows: return "rows";
    case Stage::Clustering: return "clustering";
    case Stage::LightTree: return "light tree";
    case Stage::ShadowMaps: return "shadow maps";
    case Stage::Gather: return "gather";
    case Stage::GatherCompensation: return "compensation gather";
    case Stage::GatherNear: return "near-field gather";
    case Stage::Cuts: return "cuts";
    case Stage::DirectOnlySamples: return "direct-light samples";
    case Stage::Resolve: return "resolve";
  }
  return "?";
}

std::vector<Pass> stagePasses(Stage stage) {
  switch (stage) {
    case Stage::PrimaryHits: return {Pass::TracePrimary};
    case Stage::CompensationPaths: return {Pass::TraceCompensation};
    case Stage::CausticPaths: return {Pass::TraceCaustics};
    case Stage::LightSet: return {Pass::GenerateVpls};
    case Stage::Rows: return {Pass::RenderShadowMaps, Pass::GatherRows};
    case Stage::ShadowMaps: return {Pass::RenderShadowMaps};
    case Stage::Gather: return {Pass::GatherVpls};
    case Stage::GatherCompensation: return {Pass::GatherCompensation};
    case Stage::GatherNear: return {Pass::GatherNear};
    case Stage::Cuts: return {Pass::GatherCuts};
    case Stage::DirectOnlySamples: return {Pass::TracePrimary};
    case Stage::Resolve: return {Pass::ResolveImage};
    case Stage::SphereRadii:
    case Stage::NearField:
    case Stage::Clustering:
    case Stage::LightTree: return {};
  }
  return {};
}

bool ManyLightPlan::has(Stage stage) const { return std::find(stages.begin(), stages.end(), stage) != stages.end(); }

namespace {

bool perSample(Stage s) { return s == Stage::PrimaryHits || s == Stage::CompensationPaths || s == Stage::CausticPaths; }
bool perBatch(Stage s) { return s == Stage::ShadowMaps || s == Stage::Gather || s == Stage::GatherCompensation; }

std::string stageLabel(Stage stage) {
  std::vector<Pass> passes = stagePasses(stage);
  if (stage == Stage::Rows && passes.size() == 2) return "[render_shadow_maps at the rows,] gather_rows";
  if (passes.empty()) return std::string(stageName(stage)) + " (host)";
  std::string out;
  for (Pass p : passes) out += (out.empty() ? "" : ", ") + std::string(passName(p));
  if (stage == Stage::DirectOnlySamples) out += " (direct light only)";
  return out;
}

// The cluster bound (light_cuts.glsl) is a point light's, and the lights a cut picks see by shadow rays.
void refuseWhatLightcutsCannotBound(LightSelection selection, bool spheres, bool compensate, VplVisibility visibility) {
  const std::string option = std::string(LightSelectionSettings::kOption) + " " + lightSelectionName(selection);
  if (spheres) throw UsageError(option + " bounds point lights only: --light-model vsl has no cluster bound here");
  if (compensate)
    throw UsageError(option + " with --compensate: the compensation paths' receivers would need cuts of their own; "
                     "compensate with --light-selection all or row-column");
  if (visibility != VplVisibility::Ray)
    throw UsageError(option + " sees each light it picks by a shadow ray: --visibility ray (a shadow map for every "
                     "light of the set would cost more than the cuts)");
}

LightCutConfig lightCutConfig(LightSelection selection, const SettingsView<ManyLightSettings>& settings) {
  LightCutConfig c;
  c.stochastic = selection == LightSelection::StochasticLightcuts;
  if (c.stochastic) {
    c.maxCut = settings.get<StochasticLightcutSettings>().cutSize;
  } else {
    const LightcutSettings& s = settings.get<LightcutSettings>();
    c.cutError = s.cutError;
    c.maxCut = s.maxCut;
  }
  c.choiceSeed = settings.get<LightTreeSettings>().choiceSeed;
  return c;
}

// The settings' spp as the many-light pipeline reads it: primary hits, each gathering every light.
uint32_t manyLightSamplesPerPixel(const FrameSettings& frame) {
  const uint32_t spp = frame.samplesPerPixel.value_or(1);
  if (spp > kMaxManyLightSamplesPerPixel)
    throw UsageError("--spp " + std::to_string(spp) + ": a many-light render takes at most " +
                     std::to_string(kMaxManyLightSamplesPerPixel) + " samples a pixel");
  return spp;
}

}  // namespace

uint32_t primaryHitsGroupSamples(uint32_t width, uint32_t height, uint32_t samplesPerPixel) {
  const uint64_t perSample = uint64_t(width) * height * sizeof(gpu::PrimaryHit);
  const uint64_t fit = perSample ? kPrimaryHitsGroupBytes / perSample : samplesPerPixel;
  return uint32_t(std::clamp<uint64_t>(fit, 1, std::max(samplesPerPixel, 1u)));
}

ManyLightPlan planManyLight(const FrameSettings& frame, const SettingsView<ManyLightSettings>& settings,
                            const SceneFeatures& scene, const std::optional<ProgressiveIteration>& iteration) {
  ManyLightPlan plan;
  const LightSelectionSettings& selection = settings.get<LightSelectionSettings>();
  const LightModelSettings& model = settings.get<LightModelSettings>();
  const bool spheres = model.model == LightModel::Spheres;
  const bool rowColumn = selection.selection == LightSelection::RowColumn;
  const bool lightcuts =
      selection.selection == LightSelection::Lightcuts || selection.selection == LightSelection::StochasticLightcuts;
  plan.selection = selection.selection;
  // Row-column sampling draws its rows among the image's pixels: a window draws its own, so its image is
  // not the whole frame's draw there but another unbiased estimate of the same brute-force pixels.
  plan.place(frame.film());
  plan.seed = frame.seed;
  plan.samplesPerPixel = manyLightSamplesPerPixel(frame);
  plan.samplesPerGroup = primaryHitsGroupSamples(plan.width, plan.height, plan.samplesPerPixel);

  const DirectLightSettings& direct = settings.get<DirectLightSettings>();
  plan.directSamples = direct.samples;
  if (direct.pixelSamples) {
    if (*direct.pixelSamples < plan.samplesPerPixel)
      throw UsageError("--direct-spp " + std::to_string(*direct.pixelSamples) + " is below --spp " +
                       std::to_string(plan.samplesPerPixel) + ": every gathering sample is a direct-light sample too");
    plan.directOnlyPixelSamples = *direct.pixelSamples - plan.samplesPerPixel;
  }
  // An iteration's pixel samples are its direct-light samples (the gathering ones are their first).
  plan.iterationPixels = iterationPixelSamples(iteration, plan.directPixelSamples());
  plan.throughNearMirrors = settings.get<NearMirrorSettings>().through;

  plan.lights = LightSetConfig{settings.get<LightSetSettings>().count, frame.seed, kDefaultLightChunkCapacity,
                               spheres || rowColumn || lightcuts ? LightResidency::Resident : LightResidency::Streamed};
  plan.model = LightModelConfig{model.diffuseEmission, spheres, 1, frame.seed};
  if (spheres) {
    const SphericalLightSettings& s = settings.get<SphericalLightSettings>();
    plan.sphereNeighbours = s.neighbours;
    plan.model.vslSamples = s.samples;
  }
  plan.visibility = settings.get<VisibilitySettings>().mode;
  if (usesShadowMaps(plan.visibility)) plan.shadowMapSize = settings.get<ShadowMapSettings>().size;
  plan.clamp = settings.get<ClampSettings>().clamp.value_or(Clamp{spheres ? ClampMode::Off : ClampMode::Auto});
  // Iteration I of a progressive render clamps as a render of (I + 1) times its lights would.
  if (plan.clamp.mode == ClampMode::Progressive) plan.clampLightMultiple = (iteration ? iteration->index : 0) + 1;
  plan.caustics = settings.get<CausticsSettings>().mode;
  plan.causticsApart = causticsApart(plan.caustics, scene);
  // Compensation adds back a point light's clamped f_r G; a sphere's clamp bounds its cone integral,
  // whose residual no compensation path estimates: spheres never read it.
  bool compensate = false;
  if (!spheres && plan.clamp.mode != ClampMode::Off) {
    const CompensationSettings& c = settings.get<CompensationSettings>();
    compensate = c.enabled;
    plan.compensationPathsPerHit = c.pathsPerHit;
  }
  if (lightcuts) {
    refuseWhatLightcutsCannotBound(selection.selection, spheres, compensate, plan.visibility);
    plan.cuts = lightCutConfig(selection.selection, settings);
  }
  bool nearField = false;
  if (rowColumn) {
    plan.rowColumn = settings.get<RowColumnSettings>();
    nearField = plan.rowColumn.nearField && plan.clamp.mode != ClampMode::Off;  // its radius follows c
  }

  plan.stages.push_back(Stage::PrimaryHits);
  if (compensate) plan.stages.push_back(Stage::CompensationPaths);
  if (plan.caustics == CausticMode::LightTraced && plan.causticsApart) plan.stages.push_back(Stage::CausticPaths);
  plan.stages.push_back(Stage::LightSet);
  if (spheres) plan.stages.push_back(Stage::SphereRadii);
  if (nearField) plan.stages.push_back(Stage::NearField);
  if (rowColumn && plan.rowColumn.columnSelection == ColumnSelection::Clusters) plan.stages.push_back(Stage::Rows);
  if (rowColumn) plan.stages.push_back(Stage::Clustering);
  if (lightcuts) plan.stages.push_back(Stage::LightTree);
  if (usesShadowMaps(plan.visibility)) plan.stages.push_back(Stage::ShadowMaps);
  plan.stages.push_back(lightcuts ? Stage::Cuts : Stage::Gather);
  if (compensate) plan.stages.push_back(Stage::GatherCompensation);
  if (nearField) plan.stages.push_back(Stage::GatherNear);
  if (plan.directOnlyPixelSamples > 0) plan.stages.push_back(Stage::DirectOnlySamples);
  plan.stages.push_back(Stage::Resolve);
  return plan;
}

// The per-sample stages lead (they come first), the per-batch ones stand together where the first of
// them stands, every other stage in its place.
std::string describePlan(const ManyLightPlan& plan) {
  auto labels = [&](bool (*in)(Stage)) {
    std::string out;
    for (Stage s : plan.stages)
      if (in(s)) out += (out.empty() ? "" : ", ") + stageLabel(s);
    return out;
  };
  std::string out = "per sample: " + labels(perSample);
  bool batchWritten = false;
  for (Stage s : plan.stages) {
    if (perSample(s) || (perBatch(s) && batchWritten)) continue;
    if (perBatch(s)) {
      out += "; per " + std::to_string(ShadowMaps::kBatch) + " lights: " + labels(perBatch);
      batchWritten = true;
    } else {
      out += "; " + stageLabel(s);
    }
  }
  return out;
}

std::string describeStages(const ManyLightPlan& plan) {
  std::string out;
  for (Stage s : plan.stages) {
    std::string what;
    switch (s) {
      case Stage::PrimaryHits:
        what = std::to_string(plan.samplesPerPixel) + " a pixel, " + std::to_string(plan.directSamples) + " light samples each" +
               (plan.throughNearMirrors ? ", through near mirrors" : "");
        if (plan.sampleGroups() > 1)
          what += "; " + std::to_string(plan.sampleGroups()) + " groups of " + std::to_string(plan.samplesPerGroup) +
                  (plan.samplesPerGroup == 1 ? " sample" : " samples") + ", each gathering every light";
        break;
      case Stage::CompensationPaths: what = std::to_string(plan.compensationPathsPerHit) + " paths a primary hit"; break;
      case Stage::LightSet:
        what = std::to_string(plan.lights.targetLights) + (plan.model.spherical ? " spherical" : " point") + " lights, " +
               (plan.lights.residency == LightResidency::Resident ? "resident" : "streamed");
        break;
      case Stage::SphereRadii: what = "each reaching its " + std::to_string(plan.sphereNeighbours) + "th nearest light"; break;
      case Stage::Rows: what = std::to_string(plan.rowColumn.rows) + " rows"; break;
      case Stage::Clustering: what = std::to_string(plan.rowColumn.columns) + " columns"; break;
      case Stage::Cuts:
        what = plan.cuts.stochastic ? std::to_string(plan.cuts.maxCut) + " clusters, a light drawn in each"
                                    : "error bound " + option_detail::formatNumber(plan.cuts.cutError) +
                                          " of the estimate, at most " + std::to_string(plan.cuts.maxCut) + " clusters";
        break;
      case Stage::ShadowMaps: what = std::to_string(plan.shadowMapSize) + "^2 texels a light"; break;
      case Stage::DirectOnlySamples: what = std::to_string(plan.directOnlyPixelSamples) + " a pixel"; break;
      default: break;
    }
    const std::string passes = stagePasses(s).empty() ? "on the host" : stageLabel(s);
    out += "  " + std::string(stageName(s)) + ": " + passes + (what.empty() ? "" : " (" + what + ")") + "\n";
  }
  return out;
}

float automaticClampValue(double lights, double surfaceArea) {
  return float(lights / (M_PI * std::max(surfaceArea, 1e-12)));
}

float clampValue(const ManyLightPlan& plan, const SceneSummary& summary) {
  switch (plan.clamp.mode) {
    case ClampMode::Off: return std::numeric_limits<float>::infinity();
    case ClampMode::Fixed: return plan.clamp.value;
    case ClampMode::Auto:
    case ClampMode::Progressive: break;
  }
  return automaticClampValue(double(plan.lights.targetLights) * plan.clampLightMultiple, summary.surfaceArea);
}

nlohmann::json clampJson(float clampValue) {
  return std::isinf(clampValue) ? nlohmann::json("off") : nlohmann::json(clampValue);
}

namespace {

ManyLightFrameConfig frameConfig(const ManyLightPlan& plan, float clamp) {
  return ManyLightFrameConfig{plan.film(), plan.samplesPerPixel, plan.samplesPerGroup, plan.lights,
                              GatherConfig{plan.visibility, plan.model, clamp, plan.causticsApart},
                              plan.shadowMapSize, plan.throughNearMirrors};
}

// Runs a plan's stages in their order (pipeline.h lists them).
class ManyLightRenderer {
 public:
  ManyLightRenderer(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const ManyLightPlan& plan)
      : ctx_(ctx), plan_(plan), clamp_(clampValue(plan, scene.summary)),
        frame_(ctx, pipelines, scene, frameConfig(plan, clamp_)) {
    // The direct light's pixel samples per gathering sample: what the stages that add direct light scale by.
    const float directWeight = float(plan.directPixelSamples()) / float(plan.samplesPerPixel);
    if (plan.has(Stage::CompensationPaths))
      compensation_.emplace(frame_, plan.compensationPathsPerHit, plan.causticsApart, clamp_, plan.seed, directWeight);
    if (plan.has(Stage::CausticPaths)) caustics_.emplace(frame_, plan.seed, directWeight);
  }

  RenderOutput render(const ProgressFn& progress) {
    const auto start = std::chrono::steady_clock::now();
    progress_ = progress;
    for (group_ = 0; group_ < plan_.sampleGroups(); ++group_) renderGroup();
    group_ = plan_.sampleGroups() - 1;  // what is left is the last group's: its progress ends at 1
    return finish(start);
  }

 private:
  // One group of samples: their primary hits (and paths), then every light gathered at them.
  void renderGroup() {
    const uint32_t first = group_ * plan_.samplesPerGroup;
    groupSamples_ = std::min(plan_.samplesPerGroup, plan_.samplesPerPixel - first);
    for (uint32_t slot = 0; slot < groupSamples_; ++slot) traceSample(first + slot, slot);
    if (plan_.lights.residency == LightResidency::Resident) {
      // Every light at once: the spheres' radii and the rows need the whole set.
      if (group_ == 0) generateResidentLights();
      if (plan_.selection == LightSelection::RowColumn) {
        gatherRowColumnSelection();
      } else if (plan_.has(Stage::Cuts)) {
        gatherCuts();
      } else {
        const size_t chunks = frame_.lights.chunks().size();
        for (size_t c = 0; c < chunks; ++c) {
          report(0.4 + 0.6 * double(c) / double(chunks), Stage::Gather);
          gatherSelection(frame_.lights.all(frame_.lights.chunks()[c]));
        }
      }
    } else {
      // Each chunk is gathered as soon as it is complete: generation's progress is the group's.
      if (group_ > 0) frame_.lights.restart();
      frame_.lights.generate([&](const LightChunk& chunk) { gatherSelection(frame_.lights.all(chunk)); },
                             spanOf(0.0, 1.0, Stage::Gather));
    }
    if (compensation_) compensation_->releaseReceivers();
  }

  void generateResidentLights() {
    frame_.lights.generate([](const LightChunk&) {}, spanOf(0.0, 0.3, Stage::LightSet));
    if (plan_.has(Stage::SphereRadii)) {
      report(0.3, Stage::SphereRadii);
      radii_ = assignSphereRadii(frame_.stage, frame_.lights, plan_.sphereNeighbours);
    }
  }

  // Pixel sample `sample`, its hits into the group's slot `slot`.
  void traceSample(uint32_t sample, uint32_t slot) {
    frame_.primary.trace(sample, plan_.seed, renderPixelSamples(plan_.iterationPixels, plan_.seed), plan_.directSamples,
                         frame_.direct.address, slot);
    if (compensation_) compensation_->tracePaths(sample, slot);
    if (caustics_) caustics_->trace(sample);
  }

  // fraction: of the current group's work.
  void report(double fraction, Stage stage) const {
    if (progress_) progress_((group_ + fraction) / plan_.sampleGroups(), stageName(stage));
  }
  // A progress callback that maps [0, 1] onto [from, to] of the group, in `stage`.
  ProgressFn spanOf(double from, double to, Stage stage) const {
    if (!progress_) return {};
    return [this, from, to, stage](double f, const std::string&) { report(from + (to - from) * f, stage); };
  }

  // The per-batch stages over a selection of the light set, ShadowMaps::kBatch lights at a time.
  void gatherSelection(const gpu::LightSelection& selection) {
    forEachSelectionPart(selection, ShadowMaps::kBatch, [&](const gpu::LightSelection& batch) {
      if (frame_.maps) frame_.maps->render(batch);
      for (uint32_t slot = 0; slot < groupSamples_; ++slot)
        frame_.gather.gather(passName(Pass::GatherVpls), batch, frame_.shadowMaps(), frame_.pixelTarget(slot));
      // The receivers gather the same (weighted) lights: compensation stays unbiased for a selection too.
      if (compensation_) compensation_->gatherReceivers(batch);
    });
  }

  // Row-column sampling: each sample's near field out of the matrix; the rows (at sample 0's hits) and
  // the clustering, once; the per-batch stages over the representatives for every sample; each sample's
  // near field gathered.
  void gatherRowColumnSelection() {
    if (group_ == 0) chooseRepresentatives();
    for (uint32_t slot = group_ == 0 ? 1 : 0; slot < groupSamples_; ++slot) listNearField(slot);
    report(0.75, Stage::Gather);
    if (representativeCount_ > 0) gatherSelection(frame_.lights.list(representatives_->address, representativeCount_));
    if (!nearFields_.empty()) report(0.95, Stage::GatherNear);
    for (NearField& near : nearFields_) {
      near.gather();
      near.addTo(rowColumnStats_);
    }
    nearFields_.clear();
  }

  // Lightcuts: the tree, once; each sample's cuts.
  void gatherCuts() {
    if (group_ == 0) {
      report(0.3, Stage::LightTree);
      cuts_.emplace(frame_, plan_.cuts, clamp_, plan_.causticsApart);
    }
    report(0.4, Stage::Cuts);
    for (uint32_t slot = 0; slot < groupSamples_; ++slot) cuts_->gather(slot, group_ * plan_.samplesPerGroup + slot);
  }

  void chooseRepresentatives() {
    rowColumn_.emplace(frame_, plan_.rowColumn, clamp_, plan_.seed);
    listNearField(0);  // the rows leave sample 0's near pairs out
    if (plan_.has(Stage::Rows)) {
      report(0.4, Stage::Rows);
      rowColumn_->measureRows();
    }
    report(0.7, Stage::Clustering);
    const std::vector<gpu::LightEntry> entries = rowColumn_->chooseColumns();
    rowColumn_->addTo(rowColumnStats_);
    representativeCount_ = uint32_t(entries.size());
    if (!entries.empty()) representatives_ = createBufferWith<gpu::LightEntry>(ctx_, entries, "representative lights");
  }

  // The near pairs of the hits in `slot`, and the radius its gathers leave out.
  void listNearField(uint32_t slot) {
    if (!plan_.has(Stage::NearField)) return;
    report(0.35, Stage::NearField);
    nearFields_.emplace_back(frame_, clamp_, frame_.gather.config(), rowColumn_->lightPoints(), slot);
    frame_.nearRadius[slot] = nearFields_.back().radiusUsed();
  }

  // The pixel samples past samplesPerPixel add direct light only. Their hits are not gathered, so they
  // are written over sample 0's once every gather has read those.
  void traceDirectOnlySamples() {
    if (plan_.directOnlyPixelSamples == 0) return;
    frame_.runner.flush();
    for (uint32_t sample = plan_.samplesPerPixel; sample < plan_.directPixelSamples(); ++sample)
      frame_.primary.trace(sample, plan_.seed, renderPixelSamples(plan_.iterationPixels, plan_.seed), plan_.directSamples,
                           frame_.direct.address, 0);
  }

  // How the shadow maps' visibility differs from shadow rays over the compared (pixel, light) pairs: the
  // fraction that cross 0.5 either way, the mean |V_map - V_ray|, and the energy the maps add (negative:
  // remove), as a sum over the image in its units and relative to the energy those pairs carry with
  // exact visibility (null where that is 0: a closed box lit from outside).
  void addVisibilityComparison(RenderOutput& out, float fluxScale) const {
    const CounterTotals& c = frame_.counters.totals();
    const double compared = double(c.visibilityCompared);
    const double perImage = double(fluxScale) / plan_.samplesPerPixel;
    out.methodStats["visibility_mismatch_fraction"] = compared ? c.visibilityMismatches / compared : 0.0;
    out.methodStats["visibility_mean_abs_difference"] = compared ? c.visibilityAbsDifference / compared : 0.0;
    out.methodStats["visibility_energy_moved"] = c.visibilityEnergyDifference * perImage;
    out.methodStats["visibility_ray_energy"] = c.visibilityRayEnergy * perImage;
    out.methodStats["visibility_energy_moved_relative"] =
        c.visibilityRayEnergy > 0 ? nlohmann::json(c.visibilityEnergyDifference / c.visibilityRayEnergy) : nlohmann::json(nullptr);
  }

  RenderOutput finish(std::chrono::steady_clock::time_point start) {
    frame_.runner.flush();  // the last batch's maps and gathers
    // A light's flux is a sum over light paths: normalise by their number now that it is known.
    const float fluxScale = frame_.lights.fluxScale();
    RenderOutput out;
    // The layer divides by the direct light's sample counts: before the direct-only samples add theirs.
    Image compensation = compensation_ ? compensation_->layer(fluxScale) : Image{};
    traceDirectOnlySamples();
    frame_.resolveInto(out);
    const double removed = sumRgb(downloadAll<glm::vec4>(ctx_, frame_.removed, frame_.pixels())) * fluxScale /
                           plan_.samplesPerPixel;
    const double imageEnergy = sumRgb(out.image.pixels);
    const CounterTotals& c = frame_.counters.totals();
    out.methodStats = {
        {"vpl_count", frame_.lights.lightCount()},
        {"light_paths", frame_.lights.lightPaths()},
        {"light_chunks", frame_.lights.chunks().size()},
        {"bytes_per_light", LightSet::kBytesPerLight},
        {"stages", describePlan(plan_)},
        {"light_model", plan_.model.spherical ? "vsl" : "vpl"},
        {"light_selection", lightSelectionName(plan_.selection)},
        {"clamp", clampJson(clamp_)},
        {"pairs_contributing", c.pairsContributing},
        {"pairs_clamped_fraction", c.pairsContributing ? double(c.pairsClamped) / c.pairsContributing : 0.0},
        {"energy_removed_relative", imageEnergy > 0 ? removed / imageEnergy : 0.0},
        {"direct_pixel_samples", plan_.directPixelSamples()},
        {"sample_groups", plan_.sampleGroups()},
    };
    out.methodStats.update(rowColumnStats_);
    if (cuts_) {
      // The cuts count no pairs and no clamped-away light: what gather_vpls measures is not measured.
      for (const char* key : {"pairs_contributing", "pairs_clamped_fraction", "energy_removed_relative"})
        out.methodStats.erase(key);
      cuts_->addTo(out, fluxScale, plan_.samplesPerPixel);
    }
    if (plan_.has(Stage::SphereRadii)) addSphereRadii(out.methodStats);
    if (compensation_) compensation_->addTo(out, std::move(compensation));
    if (caustics_) caustics_->addTo(out);
    else addCausticsNotTraced(out, plan_.caustics, frame_.stage.scene.features);
    if (plan_.visibility == VplVisibility::Compare) addVisibilityComparison(out, fluxScale);
    out.wallMs = millisecondsSince(start);
    report(1.0, Stage::Resolve);
    return out;
  }

  void addSphereRadii(nlohmann::json& stats) const {
    stats["vsl_neighbours"] = plan_.sphereNeighbours;
    stats["vsl_samples_per_strategy"] = plan_.model.vslSamples;
    stats["vsl_radius_ms"] = radii_.milliseconds;
    stats["vsl_median_radius"] = radii_.medianRadius;
    stats["vsl_median_radius_relative"] = radii_.medianRadiusRelative;
  }

  VulkanContext& ctx_;
  const ManyLightPlan plan_;
  const float clamp_;
  ManyLightFrame frame_;
  std::optional<Compensation> compensation_;
  std::optional<Caustics> caustics_;
  // Row-column sampling: its light points and rows, the representatives it chose, the near fields of
  // the group's samples until they are gathered.
  std::optional<RowColumnSelection> rowColumn_;
  std::optional<Buffer> representatives_;
  uint32_t representativeCount_ = 0;
  std::vector<NearField> nearFields_;
  std::optional<LightCuts> cuts_;
  nlohmann::json rowColumnStats_ = nlohmann::json::object();
  SphereRadiiStats radii_;
  ProgressFn progress_;
  uint32_t group_ = 0, groupSamples_ = 0;  // the group of samples being rendered, and its size
};

}  // namespace

RenderOutput renderManyLight(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const ManyLightPlan& plan,
                             const ProgressFn& progress) {
  return ManyLightRenderer(ctx, pipelines, scene, plan).render(progress);
}

}  // namespace manylight
