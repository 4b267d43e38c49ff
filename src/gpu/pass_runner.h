// A render is a flat list of named passes. PassRunner submits each bounded piece of a pass on its own
// (so no submission runs for long and progress can be shown), brackets it with timestamps and a debug
// label of the pass name, and sums the GPU time per name: the same name is the stats key.
#pragma once
#include <vulkan/vulkan.h>

#include <functional>
#include <string>
#include <vector>

#include "vulkan_context.h"

namespace manylight {

struct PassTiming {
  std::string name;
  double gpuMs = 0;
  uint32_t submissions = 0;
};

class PassRunner {
 public:
  explicit PassRunner(VulkanContext& ctx);
  ~PassRunner();
  PassRunner(const PassRunner&) = delete;
  PassRunner& operator=(const PassRunner&) = delete;

  // Records `record` into a fresh command buffer (after a barrier on all earlier work), submits it,
  // waits, and returns the GPU milliseconds it took.
  double run(const std::string& passName, const std::function<void(VkCommandBuffer)>& record);

  // In order of first use.
  const std::vector<PassTiming>& timings() const { return timings_; }

 private:
  VulkanContext& ctx_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  std::vector<PassTiming> timings_;
};

}  // namespace manylight
