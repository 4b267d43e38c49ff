// A render is a flat list of named passes. PassRunner records each bounded piece of a pass into the
// open batch (a command buffer), brackets it with timestamps and a debug label of the pass name, and
// submits the batch only when the host needs something from the device (flush): a count to size the
// next pass, an image to download, a progress point. The GPU time is summed per name: the same name is
// the stats key. Every wait runs the after-wait hook (the render drains its counters there).
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gpu/vulkan_context.h"

namespace manylight {

struct PassTiming {
  std::string name;
  double gpuMs = 0;
  uint32_t submissions = 0;  // batches this pass had a piece in
  uint32_t pieces = 0;       // times it was recorded (each bounded, each timed)
  double countedFlops = 0;   // floating-point operations its shaders counted (a counting run only)
};

class PassRunner {
 public:
  explicit PassRunner(VulkanContext& ctx);
  ~PassRunner();
  PassRunner(const PassRunner&) = delete;
  PassRunner& operator=(const PassRunner&) = delete;

  // Records `record` as a piece of pass `passName` into the open batch, after a barrier on all earlier
  // work. Nothing runs until flush(), or until the batch is full: then it is flushed first. Full is
  // kMaxPiecesPerBatch pieces, or kMaxCountedWorkPerBatch of `countedWork`: what the piece may add to a
  // 32-bit render counter (rays, pairs), which the after-wait hook drains at every wait.
  void record(const std::string& passName, const std::function<void(VkCommandBuffer)>& record) {
    this->record(passName, 0, record);
  }
  void record(const std::string& passName, uint64_t countedWork, const std::function<void(VkCommandBuffer)>& record);
  // Records untimed set-up work (clears) into the open batch.
  void recordSetup(const std::function<void(VkCommandBuffer)>& record);
  // Submits the open batch, waits for it, adds its timestamps to the timings and runs the after-wait
  // hook. Returns the GPU milliseconds of its pieces (0 when nothing was recorded).
  double flush();
  // record() then flush(): a pass whose result the host needs at once.
  double run(const std::string& passName, const std::function<void(VkCommandBuffer)>& record);

  void setAfterWait(std::function<void()> hook) { afterWait_ = std::move(hook); }
  // Process-wide: called after every batch's wait, when nothing is in flight, by every runner. It may
  // throw to abandon the render in progress (`manylight watch` does when a file changes); its recorded,
  // unsubmitted work is dropped.
  static void setInterruptCheck(std::function<void()> check);
  // Process-wide: while on, every piece is submitted and waited for as soon as it is recorded, so what
  // the after-wait hook drains belongs to one pass (lastBatchPass). Bench's counting run; slower.
  static void setOnePiecePerBatch(bool on);
  // The pass whose pieces alone made up the batch waited for last; null if it held several passes or none.
  PassTiming* lastBatchPass() { return lastBatchPass_ < timings_.size() ? &timings_[lastBatchPass_] : nullptr; }

  // In order of first use.
  const std::vector<PassTiming>& timings() const { return timings_; }

 private:
  static constexpr uint32_t kMaxPiecesPerBatch = 256;  // two timestamps each
  static constexpr uint64_t kMaxCountedWorkPerBatch = 1ull << 30;  // a quarter of 32 bits: headroom
  void begin();

  VulkanContext& ctx_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  bool open_ = false;
  std::vector<size_t> pieces_;  // the timing index of each recorded piece, in order
  uint64_t countedWork_ = 0;    // recorded since the last wait
  std::vector<PassTiming> timings_;
  size_t lastBatchPass_ = SIZE_MAX;
  std::function<void()> afterWait_;
};

}  // namespace manylight
