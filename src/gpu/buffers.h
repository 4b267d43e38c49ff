// Storage buffers read by shaders through device addresses, and the copies in and out of them.
#pragma once
#include <vulkan/vulkan.h>

#include <span>
#include <string>
#include <vector>

#include "gpu/vulkan_context.h"

namespace manylight {

// A buffer and its memory, released when it goes out of scope or is reset: move-only, like every GPU
// object of this renderer (PassRunner, PipelineLibrary, VulkanContext), so that a render that throws
// leaks nothing into the next one (the tests share one context).
struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  VkDeviceAddress address = 0;
  std::string name;
  void* mapped = nullptr;  // host-visible buffers (createHostBuffer) only
  VulkanContext* ctx = nullptr;

  Buffer() = default;
  ~Buffer() { reset(); }
  Buffer(Buffer&& other) noexcept { *this = std::move(other); }
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  void reset();  // releases it now (and counts the memory as freed)
};

// "N MiB", rounded up: how the size messages print bytes.
std::string mib(uint64_t bytes);

// Throws DeviceCapacityError, "WHAT needs N MiB, more than the largest buffer of ...", unless a buffer of
// `bytes` fits the device's largest (the least of maxBufferSize and maxMemoryAllocationSize).
void requireBufferFits(const VulkanContext& ctx, const std::string& what, uint64_t bytes);

// A device-local storage buffer with a device address. Throws a clear error when `bytes` exceeds the
// device's largest buffer or its memory (scene too big for the device), naming the buffer.
Buffer createBuffer(VulkanContext& ctx, VkDeviceSize bytes, const std::string& name);
// A small host-visible, coherent buffer with a device address, mapped for its lifetime: what shaders
// write and the host reads after every wait without a copy (render counters).
Buffer createHostBuffer(VulkanContext& ctx, VkDeviceSize bytes, const std::string& name);

void uploadBytes(VulkanContext& ctx, Buffer& dst, const void* data, VkDeviceSize bytes);
void downloadBytes(VulkanContext& ctx, const Buffer& src, void* data, VkDeviceSize bytes, VkDeviceSize offset = 0);
void clearBuffer(VulkanContext& ctx, Buffer& buffer);

template <class T>
Buffer createBufferWith(VulkanContext& ctx, std::span<const T> items, const std::string& name) {
  // Shaders index arrays that may be empty (no textures, no lights): keep one element's room.
  Buffer b = createBuffer(ctx, std::max<VkDeviceSize>(items.size_bytes(), sizeof(T)), name);
  if (!items.empty()) uploadBytes(ctx, b, items.data(), items.size_bytes());
  return b;
}

template <class T>
std::vector<T> downloadAll(VulkanContext& ctx, const Buffer& src, size_t count) {
  std::vector<T> items(count);
  downloadBytes(ctx, src, items.data(), count * sizeof(T));
  return items;
}
// Items [first, first + count) of src.
template <typename T>
std::vector<T> downloadRange(VulkanContext& ctx, const Buffer& src, size_t first, size_t count) {
  std::vector<T> items(count);
  downloadBytes(ctx, src, items.data(), count * sizeof(T), first * sizeof(T));
  return items;
}

// Makes earlier compute and transfer writes visible to later compute and transfer work.
void computeBarrier(VkCommandBuffer cmd);

}  // namespace manylight
