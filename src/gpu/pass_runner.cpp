#include "pass_runner.h"

#include "buffers.h"
#include "vk_check.h"

namespace manylight {

PassRunner::PassRunner(VulkanContext& ctx) : ctx_(ctx) {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = ctx.commandPool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(ctx.device, &alloc, &cmd_));
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VK_CHECK(vkCreateFence(ctx.device, &fenceInfo, nullptr, &fence_));
  VkQueryPoolCreateInfo queryInfo{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  queryInfo.queryType = VK_QUERY_TYPE_TIMESTAMP;
  queryInfo.queryCount = 2;
  VK_CHECK(vkCreateQueryPool(ctx.device, &queryInfo, nullptr, &queries_));
}

PassRunner::~PassRunner() {
  vkDestroyQueryPool(ctx_.device, queries_, nullptr);
  vkDestroyFence(ctx_.device, fence_, nullptr);
  vkFreeCommandBuffers(ctx_.device, ctx_.commandPool, 1, &cmd_);
}

double PassRunner::run(const std::string& passName, const std::function<void(VkCommandBuffer)>& record) {
  VK_CHECK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd_, &begin));
  vkCmdResetQueryPool(cmd_, queries_, 0, 2);
  if (ctx_.debugLabels) {
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = passName.c_str();
    ctx_.cmdBeginLabel(cmd_, &label);
  }
  computeBarrier(cmd_);
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, 0);
  record(cmd_);
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 1);
  if (ctx_.debugLabels) ctx_.cmdEndLabel(cmd_);
  VK_CHECK(vkEndCommandBuffer(cmd_));

  VK_CHECK(vkResetFences(ctx_.device, 1, &fence_));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  VK_CHECK(vkQueueSubmit(ctx_.queue, 1, &submit, fence_));
  ctx_.submissions++;
  VK_CHECK(vkWaitForFences(ctx_.device, 1, &fence_, VK_TRUE, UINT64_MAX));
  ctx_.hostWaits++;

  uint64_t stamps[2];
  VK_CHECK(vkGetQueryPoolResults(ctx_.device, queries_, 0, 2, sizeof(stamps), stamps, sizeof(uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  double ms = double(stamps[1] - stamps[0]) * ctx_.limits.timestampPeriod * 1e-6;
  auto it = std::find_if(timings_.begin(), timings_.end(), [&](const PassTiming& t) { return t.name == passName; });
  if (it == timings_.end()) it = timings_.insert(timings_.end(), PassTiming{passName});
  it->gpuMs += ms;
  it->submissions++;
  return ms;
}

}  // namespace manylight
