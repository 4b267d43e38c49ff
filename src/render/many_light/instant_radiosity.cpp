#include "render/many_light/instant_radiosity.h"
#include "gpu/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <optional>
#include <stdexcept>

#include "render/many_light/compensation.h"
#include "render/many_light/many_light_frame.h"
#include "render/render_common.h"
#include "shaders/many_light/vpl_types.h"

namespace manylight {
namespace {

ManyLightFrameSettings frameSettings(const InstantRadiositySettings& s, float clamp, const GpuScene& scene,
                                     uint32_t width, uint32_t height) {
  LightResidency residency = s.sphericalLights ? LightResidency::Resident : LightResidency::Streamed;
  return ManyLightFrameSettings{width, height, s.samplesPerPixel,
                                LightSetSettings{s.targetVpls, s.seed, s.lightChunkCapacity, residency},
                                gatherSettings(s, clamp, scene), s.shadowMapSize, s.throughNearMirrors};
}

class InstantRadiosityRenderer {
 public:
  InstantRadiosityRenderer(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                           const InstantRadiositySettings& settings, uint32_t width, uint32_t height)
      : ctx_(ctx), settings_(settings), plan_(planInstantRadiosity(settings, lightTracesCaustics(settings.caustics, scene))),
        clamp_(effectiveClampValue(settings, scene.summary)),
        frame_(ctx, pipelines, scene, frameSettings(settings, clamp_, scene, width, height)) {
    const float directWeight = float(settings.directPixelSamples()) / float(settings.samplesPerPixel);
    if (settings.compensate)
      compensation_.emplace(frame_, settings.compensateSpp, causticsApart(settings.caustics, scene), clamp_,
                            settings.seed, directWeight);
    if (std::count(plan_.perSample.begin(), plan_.perSample.end(), IrStage::CausticPaths))
      caustics_.emplace(frame_, settings.seed, directWeight);
  }

  RenderOutput render(const ProgressFn& progress) {
    auto start = std::chrono::steady_clock::now();
    for (uint32_t sample = 0; sample < settings_.samplesPerPixel; ++sample)
      for (IrStage stage : plan_.perSample) runSampleStage(stage, sample);
    if (plan_.sphereRadii) {
      frame_.lights.generate([](const LightChunk&) {}, progress);  // resident: radii need every light
      radii_ = assignSphereRadii(frame_.stage, frame_.lights, settings_.vslNeighbours);
      for (const LightChunk& chunk : frame_.lights.chunks()) runLightStages(chunk);
    } else {
      frame_.lights.generate([&](const LightChunk& chunk) { runLightStages(chunk); }, progress);
    }
    return finish(start);
  }

 private:
  void runLightStages(const LightChunk& chunk) {
    forEachSelectionPart(frame_.lights.all(chunk), ShadowMaps::kBatch, [&](const gpu::LightSelection& batch) {
      for (IrStage stage : plan_.perMapBatch) runLightStage(stage, batch);
    });
  }

  void runSampleStage(IrStage stage, uint32_t sample) {
    switch (stage) {
      case IrStage::PrimaryHits:
        frame_.primary.trace(sample, settings_.seed, renderPixelSamples(settings_.iterationPixels, settings_.seed),
                             settings_.directSamples, frame_.direct.address);
        break;
      case IrStage::CompensationPaths: compensation_->tracePaths(sample); break;
      case IrStage::CausticPaths: caustics_->trace(sample); break;
      default: throw std::logic_error(std::string(stageName(stage)) + " is not a per-sample stage");
    }
  }

  void runLightStage(IrStage stage, const gpu::LightSelection& batch) {
    switch (stage) {
      case IrStage::ShadowMaps: frame_.maps->render(batch); break;
      case IrStage::GatherPixels:
        for (uint32_t sample = 0; sample < settings_.samplesPerPixel; ++sample)
          frame_.gather.gather(stageName(stage), batch, frame_.shadowMaps(), frame_.pixelTarget(sample));
        break;
      case IrStage::GatherReceivers: compensation_->gatherReceivers(batch); break;
      default: throw std::logic_error(std::string(stageName(stage)) + " is not a light stage");
    }
  }

  // How the shadow maps' visibility differs from shadow rays over the compared (pixel, VPL) pairs: the
  // fraction that cross 0.5 either way, the mean |V_map - V_ray|, and the energy the maps add (negative:
  // remove), as a sum over the image in its units and relative to the energy those pairs carry with
  // exact visibility (null where that is 0: a closed box lit from outside).
  void addVisibilityComparison(RenderOutput& out, float fluxScale) const {
    double compared = double(frame_.counters.totals().visibilityCompared);
    double perImage = double(fluxScale) / settings_.samplesPerPixel;
    out.methodStats["visibility_mismatch_fraction"] = compared ? frame_.counters.totals().visibilityMismatches / compared : 0.0;
    out.methodStats["visibility_mean_abs_difference"] = compared ? frame_.counters.totals().visibilityAbsDifference / compared : 0.0;
    out.methodStats["visibility_energy_moved"] = frame_.counters.totals().visibilityEnergyDifference * perImage;
    out.methodStats["visibility_ray_energy"] = frame_.counters.totals().visibilityRayEnergy * perImage;
    out.methodStats["visibility_energy_moved_relative"] =
        frame_.counters.totals().visibilityRayEnergy > 0 ? nlohmann::json(frame_.counters.totals().visibilityEnergyDifference / frame_.counters.totals().visibilityRayEnergy)
                                        : nlohmann::json(nullptr);
  }


  // The pixel samples past samplesPerPixel add direct light only. Their hits are not gathered, so they
  // are written over sample 0's once every gather has read those.
  void traceDirectOnlySamples() {
    if (settings_.directOnlyPixelSamples == 0) return;
    frame_.runner.flush();
    for (uint32_t sample = settings_.samplesPerPixel; sample < settings_.directPixelSamples(); ++sample)
      frame_.primary.trace(sample, settings_.seed, renderPixelSamples(settings_.iterationPixels, settings_.seed),
                           settings_.directSamples, frame_.direct.address, 0);
  }

  RenderOutput finish(std::chrono::steady_clock::time_point start) {
    frame_.runner.flush();  // the last batch's shadow maps and gathers
    // VPL flux is a sum over light paths: normalise by their number now that it is known.
    const float fluxScale = frame_.lights.fluxScale();
    RenderOutput out;
    // The layer divides by the direct light's sample counts: before the direct-only samples add theirs.
    Image compensation = compensation_ ? compensation_->layer(fluxScale) : Image{};
    traceDirectOnlySamples();
    frame_.resolveInto(out);
    double removed = sumRgb(downloadAll<glm::vec4>(ctx_, frame_.removed, frame_.pixels())) * fluxScale /
                     settings_.samplesPerPixel;
    double imageEnergy = sumRgb(out.image.pixels);
    out.methodStats = {
        {"vpl_count", frame_.counters.totals().vplCount},
        {"light_paths", frame_.lights.lightPaths()},
        {"light_chunks", frame_.lights.chunks().size()},
        {"bytes_per_light", LightSet::kBytesPerLight},
        {"stages", describePlan(plan_)},
        {"clamp", clampJson(clamp_)},
        {"pairs_contributing", frame_.counters.totals().pairsContributing},
        {"pairs_clamped_fraction", frame_.counters.totals().pairsContributing ? double(frame_.counters.totals().pairsClamped) / frame_.counters.totals().pairsContributing : 0.0},
        {"energy_removed_relative", imageEnergy > 0 ? removed / imageEnergy : 0.0},
        {"direct_pixel_samples", settings_.directPixelSamples()},
    };
    if (settings_.sphericalLights) addSphereRadii(out.methodStats, settings_, radii_);
    if (compensation_) compensation_->addTo(out, std::move(compensation));
    if (caustics_) caustics_->addTo(out);
    else addCausticsNotTraced(out, settings_.caustics, frame_.stage.scene);
    if (settings_.visibility == VplVisibility::Compare) addVisibilityComparison(out, fluxScale);
    out.wallMs = millisecondsSince(start);
    return out;
  }

  VulkanContext& ctx_;
  const InstantRadiositySettings settings_;
  const InstantRadiosityPlan plan_;
  const float clamp_;
  ManyLightFrame frame_;
  std::optional<Compensation> compensation_;
  std::optional<Caustics> caustics_;
  SphereRadiiStats radii_;
};

}  // namespace

GatherSettings gatherSettings(const InstantRadiositySettings& s, float clamp, const GpuScene& scene) {
  return GatherSettings{s.visibility, LightModelSettings{s.diffuseEmission, s.sphericalLights, s.vslSamples, s.seed},
                        clamp, causticsApart(s.caustics, scene)};
}

void addSphereRadii(nlohmann::json& stats, const InstantRadiositySettings& s, const SphereRadiiStats& radii) {
  stats["vsl_neighbours"] = s.vslNeighbours;
  stats["vsl_samples_per_strategy"] = s.vslSamples;
  stats["vsl_radius_ms"] = radii.milliseconds;
  stats["vsl_median_radius"] = radii.medianRadius;
  stats["vsl_median_radius_relative"] = radii.medianRadiusRelative;
}

InstantRadiosityPlan planInstantRadiosity(const InstantRadiositySettings& settings, bool lightTracedCaustics) {
  InstantRadiosityPlan plan;
  plan.perSample.push_back(IrStage::PrimaryHits);
  if (settings.compensate) plan.perSample.push_back(IrStage::CompensationPaths);
  if (lightTracedCaustics) plan.perSample.push_back(IrStage::CausticPaths);
  plan.sphereRadii = settings.sphericalLights;
  if (usesShadowMaps(settings.visibility)) plan.perMapBatch.push_back(IrStage::ShadowMaps);
  plan.perMapBatch.push_back(IrStage::GatherPixels);
  if (settings.compensate) plan.perMapBatch.push_back(IrStage::GatherReceivers);
  return plan;
}

const char* stageName(IrStage stage) {
  switch (stage) {
    case IrStage::PrimaryHits: return "trace_primary";
    case IrStage::CompensationPaths: return "trace_compensation";
    case IrStage::CausticPaths: return "trace_caustics";
    case IrStage::ShadowMaps: return "render_shadow_maps";
    case IrStage::GatherPixels: return "gather_vpls";
    case IrStage::GatherReceivers: return "gather_compensation";
  }
  return "unknown";
}

std::string describePlan(const InstantRadiosityPlan& plan) {
  auto names = [](const std::vector<IrStage>& stages) {
    std::string out;
    for (IrStage s : stages) out += (out.empty() ? "" : ", ") + std::string(stageName(s));
    return out;
  };
  return "per sample: " + names(plan.perSample) + "; generate_vpls" +
         (plan.sphereRadii ? ", assign_sphere_radii (host), " : ", ") + "then per " +
         std::to_string(ShadowMaps::kBatch) + " lights: " + names(plan.perMapBatch) + "; then resolve_image";
}

float automaticClampValue(double lights, double surfaceArea) {
  return float(lights / (M_PI * std::max(surfaceArea, 1e-12)));
}

nlohmann::json clampJson(float clampValue) {
  return std::isinf(clampValue) ? nlohmann::json("off") : nlohmann::json(clampValue);
}

float effectiveClampValue(const InstantRadiositySettings& settings, const SceneSummary& summary) {
  switch (settings.clampMode) {
    case ClampMode::Off: return std::numeric_limits<float>::infinity();
    case ClampMode::Fixed: return settings.clampValue;
    default: return automaticClampValue(double(settings.targetVpls) * settings.clampLightMultiple, summary.surfaceArea);
  }
}

RenderOutput renderInstantRadiosity(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                                    const InstantRadiositySettings& settings, uint32_t width, uint32_t height,
                                    const ProgressFn& progress) {
  return InstantRadiosityRenderer(ctx, pipelines, scene, settings, width, height).render(progress);
}

}  // namespace manylight
