#include "gpu/pass_runner.h"

#include <algorithm>

#include "gpu/buffers.h"
#include "gpu/vk_check.h"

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
  queryInfo.queryCount = 2 * kMaxPiecesPerBatch;
  VK_CHECK(vkCreateQueryPool(ctx.device, &queryInfo, nullptr, &queries_));
}

PassRunner::~PassRunner() {
  if (open_) vkEndCommandBuffer(cmd_);  // unwinding from a throw: the batch is dropped
  vkDestroyQueryPool(ctx_.device, queries_, nullptr);
  vkDestroyFence(ctx_.device, fence_, nullptr);
  vkFreeCommandBuffers(ctx_.device, ctx_.commandPool, 1, &cmd_);
}

namespace {
std::function<void()>& interruptCheck() {
  static std::function<void()> check;
  return check;
}
}  // namespace

void PassRunner::setInterruptCheck(std::function<void()> check) { interruptCheck() = std::move(check); }

namespace {
bool& onePiecePerBatch() {
  static bool on = false;
  return on;
}
}  // namespace

void PassRunner::setOnePiecePerBatch(bool on) { onePiecePerBatch() = on; }

void PassRunner::begin() {
  if (open_) return;
  VK_CHECK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd_, &info));
  vkCmdResetQueryPool(cmd_, queries_, 0, 2 * kMaxPiecesPerBatch);
  open_ = true;
}

void PassRunner::recordSetup(const std::function<void(VkCommandBuffer)>& record) {
  begin();
  computeBarrier(cmd_);
  record(cmd_);
}

void PassRunner::record(const std::string& passName, uint64_t countedWork,
                        const std::function<void(VkCommandBuffer)>& record) {
  if (pieces_.size() == kMaxPiecesPerBatch || countedWork_ + countedWork > kMaxCountedWorkPerBatch) flush();
  countedWork_ += countedWork;
  begin();
  auto it = std::find_if(timings_.begin(), timings_.end(), [&](const PassTiming& t) { return t.name == passName; });
  if (it == timings_.end()) it = timings_.insert(timings_.end(), PassTiming{passName});
  const uint32_t query = 2 * uint32_t(pieces_.size());
  pieces_.push_back(size_t(it - timings_.begin()));
  if (ctx_.debugLabels) {
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = passName.c_str();
    ctx_.cmdBeginLabel(cmd_, &label);
  }
  computeBarrier(cmd_);
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, query);
  record(cmd_);
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, query + 1);
  if (ctx_.debugLabels) ctx_.cmdEndLabel(cmd_);
  if (onePiecePerBatch()) flush();
}

double PassRunner::flush() {
  if (!open_) return 0;
  VK_CHECK(vkEndCommandBuffer(cmd_));
  open_ = false;
  VK_CHECK(vkResetFences(ctx_.device, 1, &fence_));
  submitAndWait(ctx_, cmd_, fence_);

  double batchMs = 0;
  lastBatchPass_ = SIZE_MAX;
  if (!pieces_.empty() && std::all_of(pieces_.begin(), pieces_.end(), [&](size_t p) { return p == pieces_[0]; }))
    lastBatchPass_ = pieces_[0];
  if (!pieces_.empty()) {
    std::vector<uint64_t> stamps(2 * pieces_.size());
    VK_CHECK(vkGetQueryPoolResults(ctx_.device, queries_, 0, uint32_t(stamps.size()), stamps.size() * sizeof(uint64_t),
                                   stamps.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    std::vector<bool> inBatch(timings_.size(), false);
    for (size_t p = 0; p < pieces_.size(); ++p) {
      double ms = double(stamps[2 * p + 1] - stamps[2 * p]) * ctx_.limits.timestampPeriod * 1e-6;
      timings_[pieces_[p]].gpuMs += ms;
      timings_[pieces_[p]].pieces++;
      batchMs += ms;
      if (!inBatch[pieces_[p]]) timings_[pieces_[p]].submissions++;
      inBatch[pieces_[p]] = true;
    }
  }
  pieces_.clear();
  countedWork_ = 0;
  if (afterWait_) afterWait_();
  if (interruptCheck() && std::uncaught_exceptions() == 0) interruptCheck()();
  return batchMs;
}

double PassRunner::run(const std::string& passName, const std::function<void(VkCommandBuffer)>& record) {
  this->record(passName, record);
  return flush();
}

}  // namespace manylight
