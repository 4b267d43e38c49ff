// Vulkan error tier: every call is checked; a failure throws VulkanError naming the call, file:line and
// the VkResult, which the CLI turns into a message and a non-zero exit (never a crash).
#pragma once
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace manylight {

struct VulkanError : std::runtime_error {
  VkResult result;
  VulkanError(const std::string& what, VkResult r) : std::runtime_error(what), result(r) {}
};

// The work does not fit the device (a buffer beyond its largest, or beyond its memory): raised before
// the allocation, so before any rendering, with the numbers that do not fit. Exit 3 like other device errors.
struct DeviceCapacityError : VulkanError {
  explicit DeviceCapacityError(const std::string& what) : VulkanError(what, VK_ERROR_OUT_OF_DEVICE_MEMORY) {}
};

const char* vkResultName(VkResult result);
[[noreturn]] void throwVulkanError(VkResult result, const char* expression, const char* file, int line);

#define VK_CHECK(expression)                                                               \
  do {                                                                                     \
    VkResult vkCheckResult_ = (expression);                                                \
    if (vkCheckResult_ != VK_SUCCESS)                                                      \
      ::manylight::throwVulkanError(vkCheckResult_, #expression, __FILE__, __LINE__);      \
  } while (0)

}  // namespace manylight
