#include "render/many_light/light_cuts.h"

#include <algorithm>
#include <chrono>

#include "gpu/stopwatch.h"
#include "render/passes.h"
#include "render/render_common.h"

namespace manylight {
namespace {

// The cuts of a tile of pixels are held at once: CutState and maxCut CutEntry a pixel. A quarter of
// lavapipe's largest buffer, so that a frame of any size renders, tile after tile.
constexpr uint64_t kCutBytes = 256ull << 20;

// gpu::CutPush::refining: its counters before the lists, the first of them the lists'.
constexpr uint32_t kRefiningCounters = 8, kRefinedListCounters = 4;

uint64_t cutBytesPerPixel(uint32_t maxCut) {
  return sizeof(gpu::CutState) + uint64_t(maxCut) * sizeof(gpu::CutEntry);
}

// The lights of the set as the tree reads them, in the order of their keys (path and bounce), not of
// their slots (the light paths' atomics decide those): the tree, and so the image, are then the same
// from run to run.
std::vector<TreeLight> treeLights(const ManyLightFrame& frame, bool diffuseEmission) {
  const bool specularLobe = (frame.stage.scene.shaderFeatures & gpu::SCENE_FEATURE_SPECULAR_LOBE) != 0;
  std::vector<TreeLight> lights;
  for (const LightChunk& chunk : frame.lights.chunks()) {
    const std::vector<gpu::LightRecord> records = frame.lights.download(chunk);
    for (uint32_t i = 0; i < chunk.count; ++i)
      lights.push_back(treeLight(records[i], chunk.firstLight + i, specularLobe, diffuseEmission));
  }
  std::sort(lights.begin(), lights.end(), [](const TreeLight& a, const TreeLight& b) { return a.key < b.key; });
  return lights;
}

}  // namespace

LightCuts::LightCuts(ManyLightFrame& frame, const LightCutConfig& settings, float clampValue, bool causticsApart)
    : frame_(frame), settings_(settings), clamp_(clampValue), causticsApart_(causticsApart) {
  VulkanContext& ctx = frame_.stage.ctx;
  const auto start = std::chrono::steady_clock::now();
  tree_ = buildLightTree(treeLights(frame_, frame_.gather.config().model.diffuseEmission), causticsApart_, settings_.choiceSeed);
  treeMs_ = millisecondsSince(start);
  nodes_ = createBufferWith<gpu::LightTreeNode>(ctx, tree_.nodes, "light tree");
  const uint64_t perPixel = cutBytesPerPixel(settings_.maxCut);
  pixelsPerTile_ = uint32_t(std::clamp<uint64_t>(kCutBytes / perPixel, 64, frame_.pixels()));
  cuts_ = createBuffer(ctx, perPixel * pixelsPerTile_, "cuts");
  refining_ = createBuffer(ctx, sizeof(uint32_t) * (kRefiningCounters + 2 * uint64_t(pixelsPerTile_)), "cuts refined");
  bound_ = createBuffer(ctx, sizeof(glm::vec4) * frame_.pixels(), "cut bound");
  frame_.runner.recordSetup([&](VkCommandBuffer cmd) {
    for (Buffer* b : {&bound_, &refining_}) vkCmdFillBuffer(cmd, b->buffer, 0, VK_WHOLE_SIZE, 0);
  });
}

void LightCuts::recordMode(uint32_t mode, VkDeviceAddress hits, uint32_t first, uint32_t count, uint32_t pass) {
  std::vector<SpecConstant> constants = sceneFeatureConstants(frame_.stage.scene);
  addLightModelConstants(frame_.gather.config().model, constants);
  if (settings_.stochastic) constants.push_back({gpu::SPEC_STOCHASTIC_CUTS, 1u});
  const Pipeline& pipeline = frame_.stage.pipelines.get(passShader(Pass::GatherCuts), constants);
  const uint32_t rays = mode == gpu::CUT_REFINE ? gpu::CUT_REFINE_STEPS : mode == gpu::CUT_SAMPLE ? gpu::CUT_SAMPLE_STEPS : 1;
  frame_.runner.record(passName(Pass::GatherCuts), uint64_t(count) * rays, [&](VkCommandBuffer cmd) {
    if (mode == gpu::CUT_START) {  // no cut refined yet (gpu::CutPush::refining)
      vkCmdFillBuffer(cmd, refining_.buffer, 0, kRefinedListCounters * sizeof(uint32_t), 0);
      computeBarrier(cmd);
    }
    gpu::CutPush push{};
    push.scene = frame_.stage.scene.sceneData.address;
    push.hits = hits;
    push.nodes = nodes_.address;
    push.cuts = cuts_.address;
    push.refining = refining_.address;
    push.pass = pass;
    push.sampleIndex = sample_;
    push.seed = settings_.choiceSeed;
    push.indirect = frame_.indirect.address;
    push.bound = bound_.address;
    push.counters = frame_.stage.counters.address();
    const gpu::LightSelection lights = frame_.lights.range(0, 0);
    push.chunks = lights.chunks;
    push.chunkShift = lights.chunkShift;
    push.pixelOffset = first;
    push.pixelCount = count;
    push.mode = mode;
    push.maxCut = settings_.maxCut;
    push.cutError = settings_.cutError;
    push.clampValue = clamp_;
    push.root = tree_.root;
    push.rootWithoutCaustics = tree_.rootWithoutCaustics;
    push.causticsApart = causticsApart_ ? 1u : 0u;
    dispatch(cmd, pipeline, count, push, {frame_.stage.scene.sceneTexels.set()});
    computeBarrier(cmd);  // the next dispatch reads the cuts this one wrote
  });
}

void LightCuts::gather(uint32_t slot, uint32_t sample) {
  const VkDeviceAddress hits = frame_.primary.hits(slot);
  sample_ = sample;
  // A cut of maxCut clusters takes maxCut - 1 refinements.
  const uint32_t refinePasses = (settings_.maxCut - 1 + gpu::CUT_REFINE_STEPS - 1) / gpu::CUT_REFINE_STEPS;
  const uint32_t samplePasses = (settings_.maxCut + gpu::CUT_SAMPLE_STEPS - 1) / gpu::CUT_SAMPLE_STEPS;
  for (uint32_t first = 0; first < frame_.pixels(); first += pixelsPerTile_) {
    const uint32_t count = std::min(pixelsPerTile_, frame_.pixels() - first);
    recordMode(gpu::CUT_START, hits, first, count, 0);
    if (settings_.stochastic) {
      for (uint32_t p = 0; p < samplePasses; ++p) recordMode(gpu::CUT_SAMPLE, hits, first, count, p);
    } else {
      for (uint32_t r = 0; r < refinePasses; ++r) recordMode(gpu::CUT_REFINE, hits, first, count, r);
      recordMode(gpu::CUT_FINISH, hits, first, count, 0);
    }
  }
}

void LightCuts::addTo(RenderOutput& out, float fluxScale, uint32_t samplesPerPixel) const {
  VulkanContext& ctx = frame_.stage.ctx;
  const std::vector<uint32_t> counts = downloadAll<uint32_t>(ctx, refining_, kRefiningCounters);
  const double clusters = double(counts[4]) + 4294967296.0 * counts[5], cuts = counts[6];
  if (!settings_.stochastic) {
    const std::vector<glm::vec4> bound = downloadAll<glm::vec4>(ctx, bound_, frame_.pixels());
    Image layer{frame_.width, frame_.height, std::vector<glm::vec4>(bound.size())};
    const float scale = fluxScale / float(samplesPerPixel);
    for (size_t i = 0; i < bound.size(); ++i) layer.pixels[i] = glm::vec4(glm::vec3(bound[i]) * scale, 1.0f);
    out.layers["cut_bound"] = std::move(layer);
  }
  nlohmann::json& stats = out.methodStats[settings_.stochastic ? "stochastic_lightcuts" : "lightcuts"];
  if (settings_.stochastic) {
    stats["cut_size"] = settings_.maxCut;
  } else {
    stats["cut_error"] = settings_.cutError;
    stats["max_cut"] = settings_.maxCut;
    stats["cuts_at_max_fraction"] = cuts ? counts[7] / cuts : 0.0;
  }
  stats.update({
      {"tree_lights", tree_.lightCount},
      {"tree_nodes", tree_.nodes.size()},
      {"tree_depth", tree_.depth},
      {"tree_ms", treeMs_},
      {"cuts", cuts},
      {"mean_cut", cuts ? clusters / cuts : 0.0},
  });
}

}  // namespace manylight
