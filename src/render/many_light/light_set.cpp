#include "render/many_light/light_set.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "gpu/vk_check.h"
#include "render/passes.h"

namespace manylight {
namespace {

uint32_t checkedChunkShift(uint32_t capacity) {
  if (!std::has_single_bit(capacity) || capacity < LightSet::kMaxVplBounces)
    throw std::invalid_argument("light chunk capacity " + std::to_string(capacity) +
                                " is not a power of two of at least " + std::to_string(LightSet::kMaxVplBounces));
  return uint32_t(std::countr_zero(capacity));
}

}  // namespace

LightSet::LightSet(StageContext& stage, const LightSetConfig& settings)
    : stage_(stage), settings_(settings), chunkShift_(checkedChunkShift(settings.chunkCapacity)),
      table_(createHostBuffer(stage.ctx, kMaxChunks * sizeof(VkDeviceAddress), "light set chunk table")) {}

gpu::LightSelection LightSet::range(uint32_t firstLight, uint32_t count) const {
  return gpu::LightSelection{table_.address, 0, firstLight, 0, count, chunkShift_};
}

gpu::LightSelection LightSet::list(VkDeviceAddress entries, uint32_t count) const {
  return gpu::LightSelection{table_.address, entries, 0, 0, count, chunkShift_};
}

// A chunk's first light is its index times the capacity, whatever the chunks before it hold, so that the
// shaders find a light by shifting its index.
void LightSet::startChunk() {
  const uint32_t index = uint32_t(chunks_.size());
  if (index >= kMaxChunks)
    throw DeviceCapacityError("the light set needs more than " + std::to_string(kMaxChunks) + " chunks of " +
                              std::to_string(settings_.chunkCapacity) + " lights");
  if (storage_.empty() || settings_.residency == LightResidency::Resident)
    storage_.push_back(createBuffer(stage_.ctx, kBytesPerLight * settings_.chunkCapacity,
                                    "light set chunk " + std::to_string(index)));
  static_cast<VkDeviceAddress*>(table_.mapped)[index] = storage_.back().address;
  current_ = LightChunk{index, index << chunkShift_, 0};
  chunks_.push_back(current_);
}

// Aim the next batch at the lights still missing, using the lights per path seen so far, within the
// slots the chunk has left (a batch reserves kMaxVplBounces a path).
uint32_t LightSet::nextBatchPaths(uint32_t freeSlots) const {
  double perPath = lightPaths_ ? double(lightCount_) / lightPaths_ : 2.0;
  double wanted = (settings_.targetLights - lightCount_) / std::max(perPath, 0.05);
  uint32_t paths = std::clamp(uint32_t(std::ceil(wanted)), 1u, kMaxPathsPerBatch);
  return std::min(paths, freeSlots / kMaxVplBounces);
}

// The batch's light count is the host's to know (it sizes the passes that read the chunk): this is the one
// wait of a batch, and it also runs the work recorded for the chunks before.
uint32_t LightSet::traceBatch(uint32_t paths) {
  const Pipeline& pipeline = stage_.pipelines.get(passShader(Pass::GenerateVpls), sceneFeatureConstants(stage_.scene));
  const uint32_t capacity = paths * kMaxVplBounces;
  const uint64_t before = stage_.counters.totals().vplCount;
  stage_.runner.record(passName(Pass::GenerateVpls), [&](VkCommandBuffer cmd) {
    const VkDeviceAddress freeSlots =
        storage_.back().address + VkDeviceAddress(current_.count) * kBytesPerLight;
    gpu::GenerateVplsPush push{stage_.scene.sceneData.address, freeSlots, stage_.counters.address(),
                               uint32_t(lightPaths_), paths, capacity, settings_.seed, kMaxVplBounces,
                               kRouletteDepth};
    dispatch(cmd, pipeline, paths, push, stage_.scene.sceneTexels.set());
  });
  stage_.runner.flush();
  lightPaths_ += paths;
  // Never more than the slots: each path writes at most kMaxVplBounces lights, so this cannot clip.
  return uint32_t(std::min<uint64_t>(stage_.counters.totals().vplCount - before, capacity));
}

size_t LightSet::storageIndex(const LightChunk& chunk) const {
  return settings_.residency == LightResidency::Resident ? chunk.index : storage_.size() - 1;
}

std::vector<gpu::LightRecord> LightSet::download(const LightChunk& chunk) const {
  return downloadAll<gpu::LightRecord>(stage_.ctx, storage_.at(storageIndex(chunk)), chunk.count);
}

void LightSet::upload(const LightChunk& chunk, const std::vector<gpu::LightRecord>& records) {
  if (records.size() != chunk.count) throw std::logic_error("light chunk upload of the wrong size");
  uploadBytes(stage_.ctx, storage_.at(storageIndex(chunk)), records.data(), records.size() * sizeof(gpu::LightRecord));
}

void LightSet::restart() {
  if (settings_.residency == LightResidency::Resident) throw std::logic_error("a resident light set restarted");
  chunks_.clear();
  current_ = LightChunk{};
  lightPaths_ = 0;
  lightCount_ = 0;
}

void LightSet::generate(const std::function<void(const LightChunk&)>& onChunk, const ProgressFn& progress) {
  if (stage_.scene.data.lightCount == 0) return;
  startChunk();
  while (lightCount_ < settings_.targetLights) {
    uint32_t paths = nextBatchPaths(settings_.chunkCapacity - current_.count);
    if (paths == 0) {  // full: hand it over, start the next
      onChunk(current_);
      startChunk();
      continue;
    }
    uint32_t lights = traceBatch(paths);
    current_.count += lights;
    chunks_.back() = current_;
    lightCount_ += lights;
    if (lights == 0 && lightPaths_ > 64ull * settings_.targetLights) break;  // light escapes the scene
    if (progress) progress(std::min(1.0, double(lightCount_) / settings_.targetLights), passName(Pass::GenerateVpls));
  }
  if (current_.count > 0) onChunk(current_);
}

}  // namespace manylight
