#include "instant_radiosity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "render_common.h"
#include "vpl_types.h"

namespace manylight {
namespace {

// Light paths per generate_vpls dispatch: small enough that the last batch overshoots the VPL target by
// little, large enough to fill the device.
constexpr uint32_t kMaxPathsPerBatch = 256;
// VPLs per light path at most (the slot budget of a batch). Russian roulette ends paths long before;
// a path still alive after 32 bounces carries less than albedo^32 of its flux.
constexpr uint32_t kMaxVplBounces = 32;
constexpr uint32_t kVplRouletteDepth = 3;
// VPLs whose shadow maps exist at once: this, not the VPL count, bounds device memory.
constexpr uint32_t kShadowMapBatch = 256;
// VPLs per gather dispatch: each invocation loops over them (plus, with shadow rays, the traversal
// loops), and llvmpipe allows 65535 loop iterations per invocation in total.
constexpr uint32_t kVplsPerGatherDispatch = 64;
// Receiver slots per compensation path, on average, and at most in all (one 128 MiB buffer). Most paths
// end after one segment and leave none; an overflow is counted and reported (it would lose energy).
constexpr uint32_t kReceiversPerPath = 2;
constexpr uint32_t kMaxReceivers = (128u << 20) / sizeof(gpu::Receiver);

uint32_t visibilityMode(VplVisibility v) {
  switch (v) {
    case VplVisibility::Ray: return gpu::VISIBILITY_RAY;
    case VplVisibility::Compare: return gpu::VISIBILITY_COMPARE;
    case VplVisibility::Hybrid: return gpu::VISIBILITY_HYBRID;
    default: return gpu::VISIBILITY_SHADOW_MAP;
  }
}

double sumRgb(const std::vector<glm::vec4>& pixels) {
  double sum = 0;
  for (const auto& p : pixels) sum += double(p.x) + p.y + p.z;
  return sum;
}

class InstantRadiosityRenderer {
 public:
  InstantRadiosityRenderer(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                           const InstantRadiositySettings& settings, uint32_t width, uint32_t height)
      : ctx_(ctx), pipelines_(pipelines), scene_(scene), settings_(settings), width_(width), height_(height),
        pixels_(width * height), runner_(ctx), counters_(ctx, runner_),
        clamp_(effectiveClampValue(settings, scene.summary)) {
    allocateBuffers();  // one that does not fit throws; those before it are members, released then
  }

  void allocateBuffers() {
    const InstantRadiositySettings& settings = settings_;
    VulkanContext& ctx = ctx_;
    const uint32_t vplCapacity = kMaxPathsPerBatch * kMaxVplBounces;
    const uint32_t texels = settings.shadowMapSize * settings.shadowMapSize;
    hits_ = createBuffer(ctx, sizeof(gpu::PrimaryHit) * pixels_ * settings.samplesPerPixel, "primary hits");
    direct_ = createBuffer(ctx, sizeof(glm::vec4) * pixels_, "direct light");
    indirect_ = createBuffer(ctx, sizeof(glm::vec4) * pixels_, "VPL light");
    removed_ = createBuffer(ctx, sizeof(glm::vec4) * pixels_, "clamped-away light");
    vpls_ = createBuffer(ctx, sizeof(gpu::Vpl) * vplCapacity, "VPL batch");
    if (settings.visibility != VplVisibility::Ray)
      depths_ = createBuffer(ctx, sizeof(float) * kShadowMapBatch * texels, "shadow maps");
    clearOnDevice({&direct_, &indirect_, &removed_});
    if (settings.compensate) {
      uint64_t wanted = uint64_t(pixels_) * settings.samplesPerPixel * settings.compensateSpp * kReceiversPerPath;
      receiverCapacity_ = uint32_t(std::min<uint64_t>(wanted, kMaxReceivers));
      receivers_ = createBuffer(ctx, sizeof(gpu::Receiver) * receiverCapacity_, "compensation receivers");
      compensationDirect_ = createBuffer(ctx, sizeof(glm::vec4) * pixels_, "compensation (direct part)");
      compensationVpl_ = createBuffer(ctx, sizeof(glm::vec4) * pixels_, "compensation (VPL part)");
      clearOnDevice({&compensationDirect_, &compensationVpl_});
    }
  }

  // Recorded into the first batch: no submission of its own.
  void clearOnDevice(std::initializer_list<Buffer*> buffers) {
    runner_.recordSetup([&](VkCommandBuffer cmd) {
      for (Buffer* b : buffers) vkCmdFillBuffer(cmd, b->buffer, 0, VK_WHOLE_SIZE, 0);
    });
  }

  RenderOutput render(const ProgressFn& progress) {
    auto start = std::chrono::steady_clock::now();
    setImageSize(ctx_, scene_, width_, height_);
    for (uint32_t s = 0; s < settings_.samplesPerPixel; ++s) {
      tracePrimaryHits(s);
      if (settings_.compensate) traceCompensation(s);
    }
    uint64_t vplsDone = 0;
    while (vplsDone < settings_.targetVpls && scene_.data.lightCount > 0) {
      uint32_t batch = generateVplBatch(nextBatchPaths(vplsDone));
      for (uint32_t first = 0; first < batch; first += kShadowMapBatch) {
        uint32_t count = std::min(kShadowMapBatch, batch - first);
        if (settings_.visibility != VplVisibility::Ray) renderShadowMaps(first, count);
        gather(first, count);
        if (settings_.compensate) gatherCompensation(first, count);
      }
      vplsDone += batch;
      if (batch == 0 && lightPaths_ > 64ull * settings_.targetVpls) break;  // light escapes the scene
      if (progress) progress(std::min(1.0, double(vplsDone) / settings_.targetVpls));
    }
    return finish(start);
  }

 private:
  // Aim the next batch at the VPLs still missing, using the VPLs-per-path seen so far.
  uint32_t nextBatchPaths(uint64_t vplsDone) const {
    double perPath = lightPaths_ ? double(vplsDone) / lightPaths_ : 2.0;
    double wanted = (settings_.targetVpls - vplsDone) / std::max(perPath, 0.05);
    return std::clamp(uint32_t(std::ceil(wanted)), 1u, kMaxPathsPerBatch);
  }

  void tracePrimaryHits(uint32_t sample) {
    const Pipeline& pipeline = pipelines_.get("trace_primary", sceneFeatureConstants(scene_));
    // Each pixel sample traces up to 1 + 2 x directSamples rays (counted work: the runner waits before the
    // ray counter could wrap).
    const uint64_t rays = uint64_t(pixels_) * (1 + 2 * settings_.directSamples);
    runner_.record("trace_primary", rays, [&](VkCommandBuffer cmd) {
      forEachPixelRange(pixels_, [&](uint32_t first, uint32_t count) {
        gpu::TracePrimaryPush push{};
        push.scene = scene_.sceneData.address;
        push.hits = hitsOf(sample);
        push.direct = direct_.address;
        push.counters = counters_.address();
        push.imageSize = {width_, height_};
        push.pixelOffset = first;
        push.pixelCount = count;
        push.sampleIndex = sample;
        push.seed = settings_.seed;
        push.directSamples = settings_.directSamples;
        dispatch(cmd, pipeline, count, push);
      });
    });
  }

  // Compensation paths from the primary hits of one sample; their vertices become receivers.
  void traceCompensation(uint32_t sample) {
    const Pipeline& pipeline = pipelines_.get("trace_compensation", sceneFeatureConstants(scene_));
    // Each submission allocates receiver slots from zero, after those in use: wait for the count.
    runner_.flush();
    const uint64_t receiversBefore = counters_.totals().receiverCount;
    runner_.record("trace_compensation", [&](VkCommandBuffer cmd) {
      forEachPixelRange(pixels_, [&](uint32_t first, uint32_t count) {
        gpu::CompensationPush push{};
        push.scene = scene_.sceneData.address;
        push.hits = hitsOf(sample);
        push.receivers = receivers_.address + VkDeviceAddress(receiversUsed_) * sizeof(gpu::Receiver);
        push.direct = direct_.address;
        push.compensation = compensationDirect_.address;
        push.counters = counters_.address();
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
    runner_.flush();
    uint32_t written = uint32_t(counters_.totals().receiverCount - receiversBefore);
    uint32_t kept = std::min(written, receiverCapacity_ - receiversUsed_);
    receiverOverflow_ += written - kept;
    receiversUsed_ += kept;
  }

  void gatherCompensation(uint32_t first, uint32_t count) {
    std::vector<SpecConstant> constants = gatherConstants();
    constants.push_back({gpu::SPEC_WEIGHTED_RECEIVERS, 1u});
    const Pipeline& pipeline = pipelines_.get("gather_vpls", constants);
    for (uint32_t v = first; v < first + count; v += kVplsPerGatherDispatch) {
      const uint32_t vpls = std::min(kVplsPerGatherDispatch, first + count - v);
      runner_.record("gather_compensation", uint64_t(receiversUsed_) * vpls, [&](VkCommandBuffer cmd) {
        forEachPixelRange(receiversUsed_, [&](uint32_t receiverFirst, uint32_t receiverCount) {
          gpu::GatherPush push = gatherPush(v, vpls, first);
          push.hits = receivers_.address;
          push.removed = compensationVpl_.address;  // the compensation term's own VPL light
          push.pixelOffset = receiverFirst;
          push.pixelCount = receiverCount;
          dispatch(cmd, pipeline, receiverCount, push);
          computeBarrier(cmd);
        });
      });
    }
  }

  std::vector<SpecConstant> gatherConstants() const {
    std::vector<SpecConstant> constants = sceneFeatureConstants(scene_);
    constants.push_back({gpu::SPEC_VISIBILITY_MODE, visibilityMode(settings_.visibility)});
    constants.push_back({gpu::SPEC_VPL_EMISSION_DIFFUSE, settings_.diffuseEmission ? 1u : 0u});
    return constants;
  }

  // The push constants of a gather over VPLs [vplOffset, vplOffset + vplCount) of the batch whose maps
  // start at depthBaseVpl; the receiver fields are the caller's.
  gpu::GatherPush gatherPush(uint32_t vplOffset, uint32_t vplCount, uint32_t depthBaseVpl) const {
    gpu::GatherPush push{};
    push.scene = scene_.sceneData.address;
    push.vpls = vpls_.address;
    push.depths = depths_.address;
    push.indirect = indirect_.address;
    push.removed = removed_.address;
    push.counters = counters_.address();
    push.vplOffset = vplOffset;
    push.vplCount = vplCount;
    push.depthBaseVpl = depthBaseVpl;
    push.mapSize = settings_.shadowMapSize;
    push.clampValue = clamp_;
    return push;
  }

  // The batch's VPL count is the host's to know (it sizes the shadow-map and gather passes): this is the
  // one wait of a VPL batch, and it also runs the previous batch's shadow maps and gathers.
  uint32_t generateVplBatch(uint32_t paths) {
    const Pipeline& pipeline = pipelines_.get("generate_vpls", sceneFeatureConstants(scene_));
    const uint64_t vplsBefore = counters_.totals().vplCount;
    runner_.record("generate_vpls", [&](VkCommandBuffer cmd) {
      gpu::GenerateVplsPush push{scene_.sceneData.address, vpls_.address, counters_.address(), uint32_t(lightPaths_),
                                 paths, kMaxPathsPerBatch * kMaxVplBounces, settings_.seed, kMaxVplBounces,
                                 kVplRouletteDepth};
      dispatch(cmd, pipeline, paths, push);
    });
    runner_.flush();
    lightPaths_ += paths;
    // Never more than the slots: each path writes at most kMaxVplBounces VPLs, so this cannot clip.
    return uint32_t(std::min<uint64_t>(counters_.totals().vplCount - vplsBefore, kMaxPathsPerBatch * kMaxVplBounces));
  }

  void renderShadowMaps(uint32_t first, uint32_t count) {
    const Pipeline& pipeline = pipelines_.get("render_shadow_maps", sceneFeatureConstants(scene_));
    const uint32_t texels = settings_.shadowMapSize * settings_.shadowMapSize;
    // VPLs per dispatch so that one dispatch stays within kMaxPixelsPerDispatch threads.
    const uint32_t vplsPerDispatch = std::max(1u, kMaxPixelsPerDispatch / texels);
    runner_.record("render_shadow_maps", uint64_t(count) * texels, [&](VkCommandBuffer cmd) {
      for (uint32_t v = first; v < first + count; v += vplsPerDispatch) {
        uint32_t n = std::min(vplsPerDispatch, first + count - v);
        gpu::ShadowMapPush push{scene_.sceneData.address, vpls_.address,
                                depths_.address + VkDeviceAddress(v - first) * texels * sizeof(float),
                                counters_.address(), v, n, settings_.shadowMapSize, 0};
        dispatch(cmd, pipeline, n * texels, push);
      }
    });
  }

  // One recorded piece per sample and VPL group, so that a wait can come between any two of them.
  void gather(uint32_t first, uint32_t count) {
    const Pipeline& pipeline = pipelines_.get("gather_vpls", gatherConstants());
    for (uint32_t sample = 0; sample < settings_.samplesPerPixel; ++sample)
      for (uint32_t v = first; v < first + count; v += kVplsPerGatherDispatch) {
        const uint32_t vpls = std::min(kVplsPerGatherDispatch, first + count - v);
        runner_.record("gather_vpls", uint64_t(pixels_) * vpls, [&](VkCommandBuffer cmd) {
          forEachPixelRange(pixels_, [&](uint32_t pixelFirst, uint32_t pixelCount) {
            gpu::GatherPush push = gatherPush(v, vpls, first);
            push.hits = hitsOf(sample);
            push.pixelOffset = pixelFirst;
            push.pixelCount = pixelCount;
            dispatch(cmd, pipeline, pixelCount, push);
            computeBarrier(cmd);  // the next dispatch adds to the same pixels
          });
        });
      }
  }

  // The compensation term alone (a layer of the output), divided by each pixel's sample count: before
  // resolveImage, which writes the image over those counts.
  Image compensationLayer(float fluxScale) {
    auto direct = downloadAll<glm::vec4>(ctx_, direct_, pixels_);
    auto part = downloadAll<glm::vec4>(ctx_, compensationDirect_, pixels_);
    auto vpl = downloadAll<glm::vec4>(ctx_, compensationVpl_, pixels_);
    Image layer{width_, height_, std::vector<glm::vec4>(pixels_)};
    for (uint32_t i = 0; i < pixels_; ++i) {
      float count = std::max(direct[i].w, 1.0f);
      layer.pixels[i] = glm::vec4((glm::vec3(part[i]) + glm::vec3(vpl[i]) * fluxScale) / count, 1.0f);
    }
    return layer;
  }

  // The compensation layer and what the compensation paths did.
  void addCompensationStats(RenderOutput& out, Image layer, double imageEnergy) {
    double energy = sumRgb(layer.pixels);
    out.layers["compensation"] = std::move(layer);
    uint64_t paths = counters_.totals().compensationPaths;
    out.methodStats["compensation"] = {
        {"paths", paths},
        {"paths_per_hit", settings_.compensateSpp},
        {"first_segment_end_fraction", paths ? double(counters_.totals().compensationFirstSegmentEnds) / paths : 0.0},
        {"receiver_pairs_contributing", counters_.totals().receiverPairsContributing},
        {"receiver_pairs_clamped_fraction",
         counters_.totals().receiverPairsContributing
             ? double(counters_.totals().receiverPairsClamped) / counters_.totals().receiverPairsContributing
             : 0.0},
        {"mean_segments_per_path", paths ? double(counters_.totals().compensationSegments) / paths : 0.0},
        {"receivers", receiversUsed_},
        {"receiver_overflow", receiverOverflow_},
        {"energy_share", imageEnergy > 0 ? energy / imageEnergy : 0.0}};
  }

  // How the shadow maps' visibility differs from shadow rays over the compared (pixel, VPL) pairs: the
  // fraction that cross 0.5 either way, the mean |V_map - V_ray|, and the energy the maps add (negative:
  // remove), as a sum over the image in its units and relative to the energy those pairs carry with
  // exact visibility (null where that is 0: a closed box lit from outside).
  void addVisibilityComparison(RenderOutput& out, float fluxScale) const {
    double compared = double(counters_.totals().visibilityCompared);
    double perImage = double(fluxScale) / settings_.samplesPerPixel;
    out.methodStats["visibility_mismatch_fraction"] = compared ? counters_.totals().visibilityMismatches / compared : 0.0;
    out.methodStats["visibility_mean_abs_difference"] = compared ? counters_.totals().visibilityAbsDifference / compared : 0.0;
    out.methodStats["visibility_energy_moved"] = counters_.totals().visibilityEnergyDifference * perImage;
    out.methodStats["visibility_ray_energy"] = counters_.totals().visibilityRayEnergy * perImage;
    out.methodStats["visibility_energy_moved_relative"] =
        counters_.totals().visibilityRayEnergy > 0 ? nlohmann::json(counters_.totals().visibilityEnergyDifference / counters_.totals().visibilityRayEnergy)
                                        : nlohmann::json(nullptr);
  }

  VkDeviceAddress hitsOf(uint32_t sample) const { return hits_.address + VkDeviceAddress(sample) * pixels_ * sizeof(gpu::PrimaryHit); }

  RenderOutput finish(std::chrono::steady_clock::time_point start) {
    runner_.flush();  // the last batch's shadow maps and gathers
    // VPL flux is a sum over light paths: normalise by their number now that it is known.
    float fluxScale = lightPaths_ ? float(1.0 / double(lightPaths_)) : 0.0f;
    RenderOutput out;
    Image compensation = settings_.compensate ? compensationLayer(fluxScale) : Image{};
    out.image = resolveImage(ctx_, pipelines_, runner_, direct_, &indirect_, fluxScale, width_, height_);
    double removed = sumRgb(downloadAll<glm::vec4>(ctx_, removed_, pixels_)) * fluxScale / settings_.samplesPerPixel;
    double imageEnergy = sumRgb(out.image.pixels);
    out.passes = runner_.timings();
    out.samplesPerPixel = settings_.samplesPerPixel;
    out.nonFiniteSamples = counters_.totals().nonFiniteSamples;
    out.negativeSamples = counters_.totals().negativeSamples;
    out.raysTraced = counters_.totals().rays;
    out.counters = countersJson(counters_.totals());
    out.methodStats = {
        {"vpl_count", counters_.totals().vplCount},
        {"light_paths", lightPaths_},
        {"clamp", std::isinf(clamp_) ? nlohmann::json("off") : nlohmann::json(clamp_)},
        {"pairs_contributing", counters_.totals().pairsContributing},
        {"pairs_clamped_fraction", counters_.totals().pairsContributing ? double(counters_.totals().pairsClamped) / counters_.totals().pairsContributing : 0.0},
        {"energy_removed_relative", imageEnergy > 0 ? removed / imageEnergy : 0.0},
    };
    if (settings_.compensate) addCompensationStats(out, std::move(compensation), imageEnergy);
    if (settings_.visibility == VplVisibility::Compare) addVisibilityComparison(out, fluxScale);
    out.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
  }

  VulkanContext& ctx_;
  PipelineLibrary& pipelines_;
  GpuScene& scene_;
  const InstantRadiositySettings settings_;
  const uint32_t width_, height_, pixels_;
  PassRunner runner_;
  CounterBuffer counters_;
  const float clamp_;
  Buffer hits_, direct_, indirect_, removed_, vpls_, depths_;
  Buffer receivers_, compensationDirect_, compensationVpl_;
  uint32_t receiverCapacity_ = 0, receiversUsed_ = 0;
  uint64_t receiverOverflow_ = 0;
  uint64_t lightPaths_ = 0;
};

}  // namespace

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
