#include "gpu/texel_buffer_set.h"

#include "gpu/vk_check.h"

namespace manylight {

TexelBufferSet::TexelBufferSet(VulkanContext& ctx, VkDescriptorSetLayout layout, const std::vector<View>& views)
    : ctx_(&ctx) {
  for (const View& v : views) {
    VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    info.buffer = v.buffer->buffer;
    info.format = v.format;
    info.range = VK_WHOLE_SIZE;
    VkBufferView view = VK_NULL_HANDLE;
    VK_CHECK(vkCreateBufferView(ctx.device, &info, nullptr, &view));
    views_.push_back(view);
  }
  VkDescriptorSetAllocateInfo allocateInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  allocateInfo.descriptorPool = ctx.descriptorPool;
  allocateInfo.descriptorSetCount = 1;
  allocateInfo.pSetLayouts = &layout;
  VK_CHECK(vkAllocateDescriptorSets(ctx.device, &allocateInfo, &set_));
  std::vector<VkWriteDescriptorSet> writes(views_.size());
  for (uint32_t i = 0; i < views_.size(); ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set_;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    writes[i].pTexelBufferView = &views_[i];
  }
  vkUpdateDescriptorSets(ctx.device, uint32_t(writes.size()), writes.data(), 0, nullptr);
}

TexelBufferSet& TexelBufferSet::operator=(TexelBufferSet&& other) noexcept {
  if (this != &other) {
    reset();
    ctx_ = std::exchange(other.ctx_, nullptr);
    views_ = std::move(other.views_);
    other.views_.clear();
    set_ = std::exchange(other.set_, VK_NULL_HANDLE);
  }
  return *this;
}

void TexelBufferSet::reset() {
  if (!ctx_) return;
  if (set_) vkFreeDescriptorSets(ctx_->device, ctx_->descriptorPool, 1, &set_);
  for (VkBufferView view : views_) vkDestroyBufferView(ctx_->device, view, nullptr);
  views_.clear();
  set_ = VK_NULL_HANDLE;
  ctx_ = nullptr;
}

std::vector<TexelBufferSet::View> viewsOfOneBuffer(const Buffer& buffer, std::span<const VkFormat> formats) {
  std::vector<TexelBufferSet::View> views;
  for (VkFormat format : formats) views.push_back({&buffer, format});
  return views;
}

}  // namespace manylight
