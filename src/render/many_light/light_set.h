// The light set stage: virtual point lights deposited along light paths (generate_vpls), stored on the
// device in the compact LightRecord (76 bytes a light) in chunks of a fixed power-of-two capacity, found
// by the shaders through a table of chunk addresses: light i is slot i & (capacity - 1) of chunk
// i >> log2(capacity). Later stages read a gpu::LightSelection of it: a contiguous range, or a list of
// (light, weight) entries.
//
// Streamed (instant radiosity): one chunk's storage, reused; each chunk is handed to the caller when it is
// complete, and its lights are gone once the next chunk starts, so device memory does not grow with the
// light count. Resident (what row-column sampling needs: every light at once): a buffer per chunk, all
// kept, device memory 76 bytes a light (1M lights: 76 MB).
#pragma once
#include <functional>

#include "render/render_output.h"
#include "render/many_light/stage_context.h"
#include "shaders/many_light/vpl_types.h"

namespace manylight {

enum class LightResidency { Streamed, Resident };

constexpr uint32_t kDefaultLightChunkCapacity = 1u << 14;  // 1.1 MB: a 4096-VPL render needs one

struct LightSetConfig {
  uint64_t targetLights = 4096;  // light paths are traced until at least this many lights exist
  uint32_t seed = 1;
  uint32_t chunkCapacity = kDefaultLightChunkCapacity;  // a power of two, at least kMaxVplBounces
  LightResidency residency = LightResidency::Streamed;
};

// Lights [firstLight, firstLight + count) of the set, all in chunk `index`.
struct LightChunk {
  uint32_t index = 0;
  uint32_t firstLight = 0;
  uint32_t count = 0;
};

class LightSet {
 public:
  // Light paths per generate_vpls dispatch at most: small enough that the last batch overshoots the
  // target by little, large enough to fill the device.
  static constexpr uint32_t kMaxPathsPerBatch = 256;
  // VPLs per light path at most: a batch reserves this many slots a path. Russian roulette ends paths long
  // before; a path still alive after 32 bounces carries less than albedo^32 of its flux.
  static constexpr uint32_t kMaxVplBounces = 32;
  static constexpr uint32_t kRouletteDepth = 3;
  static constexpr uint32_t kMaxChunks = 1u << 16;  // the chunk table's entries
  static constexpr size_t kBytesPerLight = sizeof(gpu::LightRecord);

  LightSet(StageContext& stage, const LightSetConfig& settings);
  LightSet(const LightSet&) = delete;
  LightSet& operator=(const LightSet&) = delete;

  // Traces light paths until settings.targetLights lights exist (or, where light escapes the scene, 64
  // paths per wanted light have found none), and calls onChunk for every chunk once it is complete:
  // recorded work it adds runs before the chunk's storage is reused. progress gets the fraction generated.
  void generate(const std::function<void(const LightChunk&)>& onChunk, const ProgressFn& progress = {});

  // Forgets the lights generated (Streamed): the next generate() traces the same light paths again, the
  // same lights, into the same storage, once the work recorded on it has run.
  void restart();

  // A contiguous range of lights, weight 1 each.
  gpu::LightSelection range(uint32_t firstLight, uint32_t count) const;
  gpu::LightSelection all(const LightChunk& chunk) const { return range(chunk.firstLight, chunk.count); }
  // Entries [0, count) of a device list of gpu::LightEntry.
  gpu::LightSelection list(VkDeviceAddress entries, uint32_t count) const;

  uint64_t lightPaths() const { return lightPaths_; }
  uint64_t lightCount() const { return lightCount_; }
  // The flux of a light is a sum over light paths: what the image's light is scaled by once all are traced.
  float fluxScale() const { return lightPaths_ ? float(1.0 / double(lightPaths_)) : 0.0f; }
  const std::vector<LightChunk>& chunks() const { return chunks_; }
  uint32_t chunkCapacity() const { return settings_.chunkCapacity; }  // Resident: every chunk so far
  // The lights of a chunk, read back (Resident, or Streamed while the chunk is the current one).
  std::vector<gpu::LightRecord> download(const LightChunk& chunk) const;
  // Writes a chunk's lights back (the sphere radii stage): records.size() == chunk.count.
  void upload(const LightChunk& chunk, const std::vector<gpu::LightRecord>& records);

 private:
  uint32_t nextBatchPaths(uint32_t freeSlots) const;
  uint32_t traceBatch(uint32_t paths);  // returns the lights it deposited
  void startChunk();

  StageContext& stage_;
  const LightSetConfig settings_;
  const uint32_t chunkShift_;
  Buffer table_;                 // host-visible: DeviceAddress per chunk
  size_t storageIndex(const LightChunk& chunk) const;  // which storage_ holds the chunk
  std::vector<Buffer> storage_;  // Streamed: one, reused; Resident: one per chunk
  std::vector<LightChunk> chunks_;
  LightChunk current_;
  uint64_t lightPaths_ = 0, lightCount_ = 0;
};

}  // namespace manylight
