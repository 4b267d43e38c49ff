// A descriptor set of uniform texel buffers over existing buffers (the BVH's nodes and triangles, a batch
// of shadow maps): the views and the set, released together. Move-only, like Buffer.
#pragma once
#include <vulkan/vulkan.h>

#include <span>
#include <utility>
#include <vector>

#include "gpu/buffers.h"

namespace manylight {

class TexelBufferSet {
 public:
  struct View {
    const Buffer* buffer;
    VkFormat format;
  };

  TexelBufferSet() = default;
  // Binding i of `layout` (a layout of texel buffers only, vulkan_context.h) views views[i].
  TexelBufferSet(VulkanContext& ctx, VkDescriptorSetLayout layout, const std::vector<View>& views);
  ~TexelBufferSet() { reset(); }
  TexelBufferSet(TexelBufferSet&& other) noexcept { *this = std::move(other); }
  TexelBufferSet& operator=(TexelBufferSet&& other) noexcept;
  TexelBufferSet(const TexelBufferSet&) = delete;
  TexelBufferSet& operator=(const TexelBufferSet&) = delete;

  VkDescriptorSet set() const { return set_; }
  void reset();

 private:
  VulkanContext* ctx_ = nullptr;
  std::vector<VkBufferView> views_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

// One view of `buffer` per format (sets whose bindings read nothing: PipelineLibrary's empty sets).
std::vector<TexelBufferSet::View> viewsOfOneBuffer(const Buffer& buffer, std::span<const VkFormat> formats);

}  // namespace manylight
