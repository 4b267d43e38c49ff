#include "instant_radiosity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <optional>
#include <stdexcept>

#include "many_light_frame.h"
#include "render_common.h"
#include "vpl_types.h"

namespace manylight {
namespace {

// Receiver slots per compensation path, on average, and at most in all (one 128 MiB buffer). Most paths
// end after one segment and leave none; an overflow is counted and reported (it would lose energy).
constexpr uint32_t kReceiversPerPath = 2;
constexpr uint32_t kMaxReceivers = (128u << 20) / sizeof(gpu::Receiver);

double sumRgb(const std::vector<glm::vec4>& pixels) {
  double sum = 0;
  for (const auto& p : pixels) sum += double(p.x) + p.y + p.z;
  return sum;
}

GatherSettings gatherSettings(const InstantRadiositySettings& s, float clamp) {
  return GatherSettings{s.visibility, s.diffuseEmission, clamp};
}

ManyLightFrameSettings frameSettings(const InstantRadiositySettings& s, float clamp, uint32_t width, uint32_t height) {
  return ManyLightFrameSettings{width, height, s.samplesPerPixel,
                                LightSetSettings{s.targetVpls, s.seed, s.lightChunkCapacity, LightResidency::Streamed},
                                gatherSettings(s, clamp), s.shadowMapSize};
}

class InstantRadiosityRenderer {
 public:
  InstantRadiosityRenderer(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                           const InstantRadiositySettings& settings, uint32_t width, uint32_t height)
      : ctx_(ctx), settings_(settings), plan_(planInstantRadiosity(settings)),
        clamp_(effectiveClampValue(settings, scene.summary)),
        frame_(ctx, pipelines, scene, frameSettings(settings, clamp_, width, height)) {
    if (settings.compensate) allocateCompensation();
  }

  RenderOutput render(const ProgressFn& progress) {
    auto start = std::chrono::steady_clock::now();
    for (uint32_t sample = 0; sample < settings_.samplesPerPixel; ++sample)
      for (IrStage stage : plan_.perSample) runSampleStage(stage, sample);
    frame_.lights.generate(
        [&](const LightChunk& chunk) {
          forEachSelectionPart(frame_.lights.all(chunk), ShadowMaps::kBatch, [&](const gpu::LightSelection& batch) {
            for (IrStage stage : plan_.perMapBatch) runLightStage(stage, batch);
          });
        },
        progress);
    return finish(start);
  }

 private:
  void allocateCompensation() {
    const uint32_t pixels = frame_.pixels();
    uint64_t wanted = uint64_t(pixels) * settings_.samplesPerPixel * settings_.compensateSpp * kReceiversPerPath;
    receiverCapacity_ = uint32_t(std::min<uint64_t>(wanted, kMaxReceivers));
    receivers_ = createBuffer(ctx_, sizeof(gpu::Receiver) * receiverCapacity_, "compensation receivers");
    compensationDirect_ = createBuffer(ctx_, sizeof(glm::vec4) * pixels, "compensation (direct part)");
    compensationVpl_ = createBuffer(ctx_, sizeof(glm::vec4) * pixels, "compensation (VPL part)");
    frame_.runner.recordSetup([&](VkCommandBuffer cmd) {  // into the first batch: no submission of its own
      for (Buffer* b : {&compensationDirect_, &compensationVpl_}) vkCmdFillBuffer(cmd, b->buffer, 0, VK_WHOLE_SIZE, 0);
    });
  }

  void runSampleStage(IrStage stage, uint32_t sample) {
    switch (stage) {
      case IrStage::PrimaryHits:
        frame_.primary.trace(sample, settings_.seed, settings_.directSamples, frame_.direct.address);
        break;
      case IrStage::CompensationPaths: traceCompensation(sample); break;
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
      case IrStage::GatherReceivers:  // the compensation term's own VPL light, into both of its sums
        frame_.gather.gather(stageName(stage), batch, frame_.shadowMaps(),
                             GatherTarget{receivers_.address, receiversUsed_, true, frame_.indirect.address,
                                          compensationVpl_.address});
        break;
      default: throw std::logic_error(std::string(stageName(stage)) + " is not a light stage");
    }
  }

  // Compensation paths from the primary hits of one sample; their vertices become receivers.
  void traceCompensation(uint32_t sample) {
    const Pipeline& pipeline = frame_.stage.pipelines.get("trace_compensation", sceneFeatureConstants(frame_.stage.scene));
    // Each submission allocates receiver slots from zero, after those in use: wait for the count.
    frame_.runner.flush();
    const uint64_t receiversBefore = frame_.counters.totals().receiverCount;
    frame_.runner.record("trace_compensation", [&](VkCommandBuffer cmd) {
      forEachPixelRange(frame_.pixels(), [&](uint32_t first, uint32_t count) {
        gpu::CompensationPush push{};
        push.scene = frame_.stage.scene.sceneData.address;
        push.hits = frame_.primary.hits(sample);
        push.receivers = receivers_.address + VkDeviceAddress(receiversUsed_) * sizeof(gpu::Receiver);
        push.direct = frame_.direct.address;
        push.compensation = compensationDirect_.address;
        push.counters = frame_.counters.address();
        push.pixelOffset = first;
        push.pixelCount = count;
        push.sampleIndex = sample;
        push.seed = settings_.seed;
        push.pathsPerHit = settings_.compensateSpp;
        push.capacity = receiverCapacity_ - receiversUsed_;
        push.clampValue = clamp_;
        dispatch(cmd, pipeline, count, push);
        computeBarrier(cmd);
      });
    });
    frame_.runner.flush();
    uint32_t written = uint32_t(frame_.counters.totals().receiverCount - receiversBefore);
    uint32_t kept = std::min(written, receiverCapacity_ - receiversUsed_);
    receiverOverflow_ += written - kept;
    receiversUsed_ += kept;
  }

  // The compensation term alone (a layer of the output), divided by each pixel's sample count: before
  // resolveImage, which writes the image over those counts.
  Image compensationLayer(float fluxScale) {
    auto direct = downloadAll<glm::vec4>(ctx_, frame_.direct, frame_.pixels());
    auto part = downloadAll<glm::vec4>(ctx_, compensationDirect_, frame_.pixels());
    auto vpl = downloadAll<glm::vec4>(ctx_, compensationVpl_, frame_.pixels());
    Image layer{frame_.width, frame_.height, std::vector<glm::vec4>(frame_.pixels())};
    for (uint32_t i = 0; i < frame_.pixels(); ++i) {
      float count = std::max(direct[i].w, 1.0f);
      layer.pixels[i] = glm::vec4((glm::vec3(part[i]) + glm::vec3(vpl[i]) * fluxScale) / count, 1.0f);
    }
    return layer;
  }

  // The compensation layer and what the compensation paths did.
  void addCompensationStats(RenderOutput& out, Image layer, double imageEnergy) {
    double energy = sumRgb(layer.pixels);
    out.layers["compensation"] = std::move(layer);
    uint64_t paths = frame_.counters.totals().compensationPaths;
    out.methodStats["compensation"] = {
        {"paths", paths},
        {"paths_per_hit", settings_.compensateSpp},
        {"first_segment_end_fraction", paths ? double(frame_.counters.totals().compensationFirstSegmentEnds) / paths : 0.0},
        {"receiver_pairs_contributing", frame_.counters.totals().receiverPairsContributing},
        {"receiver_pairs_clamped_fraction",
         frame_.counters.totals().receiverPairsContributing
             ? double(frame_.counters.totals().receiverPairsClamped) / frame_.counters.totals().receiverPairsContributing
             : 0.0},
        {"mean_segments_per_path", paths ? double(frame_.counters.totals().compensationSegments) / paths : 0.0},
        {"receivers", receiversUsed_},
        {"receiver_overflow", receiverOverflow_},
        {"energy_share", imageEnergy > 0 ? energy / imageEnergy : 0.0}};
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


  RenderOutput finish(std::chrono::steady_clock::time_point start) {
    frame_.runner.flush();  // the last batch's shadow maps and gathers
    // VPL flux is a sum over light paths: normalise by their number now that it is known.
    const float fluxScale = frame_.lights.fluxScale();
    RenderOutput out;
    Image compensation = settings_.compensate ? compensationLayer(fluxScale) : Image{};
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
        {"clamp", std::isinf(clamp_) ? nlohmann::json("off") : nlohmann::json(clamp_)},
        {"pairs_contributing", frame_.counters.totals().pairsContributing},
        {"pairs_clamped_fraction", frame_.counters.totals().pairsContributing ? double(frame_.counters.totals().pairsClamped) / frame_.counters.totals().pairsContributing : 0.0},
        {"energy_removed_relative", imageEnergy > 0 ? removed / imageEnergy : 0.0},
    };
    if (settings_.compensate) addCompensationStats(out, std::move(compensation), imageEnergy);
    if (settings_.visibility == VplVisibility::Compare) addVisibilityComparison(out, fluxScale);
    out.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
  }

  VulkanContext& ctx_;
  const InstantRadiositySettings settings_;
  const InstantRadiosityPlan plan_;
  const float clamp_;
  ManyLightFrame frame_;
  Buffer receivers_, compensationDirect_, compensationVpl_;
  uint32_t receiverCapacity_ = 0, receiversUsed_ = 0;
  uint64_t receiverOverflow_ = 0;
};

}  // namespace

InstantRadiosityPlan planInstantRadiosity(const InstantRadiositySettings& settings) {
  InstantRadiosityPlan plan;
  plan.perSample.push_back(IrStage::PrimaryHits);
  if (settings.compensate) plan.perSample.push_back(IrStage::CompensationPaths);
  if (usesShadowMaps(settings.visibility)) plan.perMapBatch.push_back(IrStage::ShadowMaps);
  plan.perMapBatch.push_back(IrStage::GatherPixels);
  if (settings.compensate) plan.perMapBatch.push_back(IrStage::GatherReceivers);
  return plan;
}

const char* stageName(IrStage stage) {
  switch (stage) {
    case IrStage::PrimaryHits: return "trace_primary";
    case IrStage::CompensationPaths: return "trace_compensation";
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
  return "per sample: " + names(plan.perSample) + "; generate_vpls, then per " +
         std::to_string(ShadowMaps::kBatch) + " lights: " + names(plan.perMapBatch) + "; then resolve_image";
}

float automaticClampValue(uint32_t targetVpls, double surfaceArea) {
  return float(targetVpls / (M_PI * std::max(surfaceArea, 1e-12)));
}

float effectiveClampValue(const InstantRadiositySettings& settings, const SceneSummary& summary) {
  switch (settings.clampMode) {
    case ClampMode::Off: return std::numeric_limits<float>::infinity();
    case ClampMode::Fixed: return settings.clampValue;
    default: return automaticClampValue(settings.targetVpls, summary.surfaceArea);
  }
}

RenderOutput renderInstantRadiosity(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                                    const InstantRadiositySettings& settings, uint32_t width, uint32_t height,
                                    const ProgressFn& progress) {
  return InstantRadiosityRenderer(ctx, pipelines, scene, settings, width, height).render(progress);
}

}  // namespace manylight
