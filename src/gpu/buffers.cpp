#include "gpu/buffers.h"

#include <cstring>
#include <utility>

#include "gpu/vk_check.h"

namespace manylight {
namespace {

uint32_t findMemoryType(const VulkanContext& ctx, uint32_t typeBits, VkMemoryPropertyFlags wanted) {
  for (uint32_t i = 0; i < ctx.memoryProperties.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (ctx.memoryProperties.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
  return UINT32_MAX;
}

struct RawBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize allocationSize = 0;
};

RawBuffer allocate(VulkanContext& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage, VkMemoryPropertyFlags properties,
                   const std::string& name) {
  RawBuffer raw;
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = bytes;
  info.usage = usage;
  VK_CHECK(vkCreateBuffer(ctx.device, &info, nullptr, &raw.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device, raw.buffer, &req);
  VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
  flags.flags = (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) ? VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT : 0;
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, &flags};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = findMemoryType(ctx, req.memoryTypeBits, properties);
  if (alloc.memoryTypeIndex == UINT32_MAX) alloc.memoryTypeIndex = findMemoryType(ctx, req.memoryTypeBits, 0);
  VkResult r = vkAllocateMemory(ctx.device, &alloc, nullptr, &raw.memory);
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY) {
    vkDestroyBuffer(ctx.device, raw.buffer, nullptr);
    throw DeviceCapacityError("out of device memory allocating " + mib(bytes) + " for '" + name + "' on " +
                             ctx.info.name + " (" + mib(ctx.memory.current) + " already allocated)");
  }
  VK_CHECK(r);
  VK_CHECK(vkBindBufferMemory(ctx.device, raw.buffer, raw.memory, 0));
  raw.allocationSize = req.size;
  return raw;
}

void release(VulkanContext& ctx, RawBuffer& raw) {
  vkDestroyBuffer(ctx.device, raw.buffer, nullptr);
  vkFreeMemory(ctx.device, raw.memory, nullptr);
}

// Host-visible staging memory for one copy.
template <class Fn>
void withStaging(VulkanContext& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage, Fn&& fn) {
  RawBuffer staging = allocate(ctx, bytes, usage,
                               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, "staging");
  void* mapped = nullptr;
  VK_CHECK(vkMapMemory(ctx.device, staging.memory, 0, bytes, 0, &mapped));
  fn(staging.buffer, mapped);
  vkUnmapMemory(ctx.device, staging.memory);
  release(ctx, staging);
}

// The Buffer of an allocation, with its device address, counted in the context's memory.
Buffer withAddress(VulkanContext& ctx, const RawBuffer& raw, VkDeviceSize bytes, const std::string& name) {
  Buffer b;
  b.ctx = &ctx;
  b.buffer = raw.buffer;
  b.memory = raw.memory;
  b.size = bytes;
  b.name = name;
  VkBufferDeviceAddressInfo addressInfo{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
  addressInfo.buffer = b.buffer;
  b.address = vkGetBufferDeviceAddress(ctx.device, &addressInfo);
  ctx.memory.allocated(raw.allocationSize);
  return b;
}

}  // namespace

std::string mib(uint64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MiB"; }

void requireBufferFits(const VulkanContext& ctx, const std::string& what, uint64_t bytes) {
  if (bytes > ctx.info.maxBufferBytes)
    throw DeviceCapacityError(what + " needs " + mib(bytes) + ", more than the largest buffer of " + ctx.info.name +
                              " (" + mib(ctx.info.maxBufferBytes) +
                              ", the least of maxBufferSize and maxMemoryAllocationSize): the scene or image is too "
                              "big for this device");
}

Buffer createBuffer(VulkanContext& ctx, VkDeviceSize bytes, const std::string& name) {
  requireBufferFits(ctx, "'" + name + "'", bytes);
  // Refused before the allocation: a driver that allocates from system memory (lavapipe) would not fail,
  // it would swap.
  if (ctx.info.deviceLocalHeapBytes && ctx.memory.current + bytes > ctx.info.deviceLocalHeapBytes)
    throw DeviceCapacityError("'" + name + "' needs " + mib(bytes) + ", with the " + mib(ctx.memory.current) +
                             " already allocated more than the " + mib(ctx.info.deviceLocalHeapBytes) +
                             " device-local heap of " + ctx.info.name + ": the scene or image is too big for this device");
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT |
                                   VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                   VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  return withAddress(ctx, allocate(ctx, bytes, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, name), bytes, name);
}

Buffer createHostBuffer(VulkanContext& ctx, VkDeviceSize bytes, const std::string& name) {
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
  const VkMemoryPropertyFlags hostVisible = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  Buffer b = withAddress(ctx, allocate(ctx, bytes, usage, hostVisible, name), bytes, name);
  VK_CHECK(vkMapMemory(ctx.device, b.memory, 0, bytes, 0, &b.mapped));
  memset(b.mapped, 0, bytes);
  return b;
}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this == &other) return *this;
  reset();
  buffer = std::exchange(other.buffer, VK_NULL_HANDLE);
  memory = std::exchange(other.memory, VK_NULL_HANDLE);
  size = std::exchange(other.size, 0);
  address = std::exchange(other.address, 0);
  name = std::move(other.name);
  mapped = std::exchange(other.mapped, nullptr);
  ctx = std::exchange(other.ctx, nullptr);
  return *this;
}

void Buffer::reset() {
  if (!buffer) return;
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx->device, buffer, &req);
  ctx->memory.freed(req.size);
  vkDestroyBuffer(ctx->device, buffer, nullptr);
  vkFreeMemory(ctx->device, memory, nullptr);  // unmaps a mapped one
  buffer = VK_NULL_HANDLE;
  memory = VK_NULL_HANDLE;
  size = 0;
  address = 0;
  mapped = nullptr;
}

void uploadBytes(VulkanContext& ctx, Buffer& dst, const void* data, VkDeviceSize bytes) {
  withStaging(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, [&](VkBuffer staging, void* mapped) {
    memcpy(mapped, data, bytes);
    submitAndWait(ctx, [&](VkCommandBuffer cmd) {
      VkBufferCopy region{0, 0, bytes};
      vkCmdCopyBuffer(cmd, staging, dst.buffer, 1, &region);
    });
  });
}

void downloadBytes(VulkanContext& ctx, const Buffer& src, void* data, VkDeviceSize bytes, VkDeviceSize offset) {
  withStaging(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, [&](VkBuffer staging, void* mapped) {
    submitAndWait(ctx, [&](VkCommandBuffer cmd) {
      computeBarrier(cmd);
      VkBufferCopy region{offset, 0, bytes};
      vkCmdCopyBuffer(cmd, src.buffer, staging, 1, &region);
      VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
      toHost.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
      toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr,
                           0, nullptr);
    });
    memcpy(data, mapped, bytes);
  });
}

void clearBuffer(VulkanContext& ctx, Buffer& b) {
  submitAndWait(ctx, [&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, b.buffer, 0, VK_WHOLE_SIZE, 0); });
}

void computeBarrier(VkCommandBuffer cmd) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                          VK_ACCESS_TRANSFER_WRITE_BIT;
  const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  vkCmdPipelineBarrier(cmd, stages, stages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

}  // namespace manylight
