// Instance, device selection, the compute queue, validation messages and the on-disk pipeline cache.
#pragma once
#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <iterator>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace manylight {

// Everything a benchmark needs to name the device it ran on, and why a device was passed over.
struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  std::string type;  // "discrete", "integrated", "virtual", "cpu", "other"
  uint32_t vendorId = 0;
  uint32_t deviceId = 0;
  uint32_t apiVersion = 0;
  uint32_t driverVersion = 0;
  uint32_t driverId = 0;
  std::string driverName;
  std::string driverInfo;
  std::string deviceUuid;
  std::string driverUuid;
  // The largest single buffer: every buffer is reached through its device address, so the descriptor
  // limit maxStorageBufferRange does not apply; maxBufferSize (Vulkan 1.3) and maxMemoryAllocationSize do.
  uint64_t maxBufferBytes = 0;
  uint64_t deviceLocalHeapBytes = 0;  // the largest device-local heap
  uint32_t maxTexelBufferElements = 0;  // the scene texel buffers hold up to 5 a triangle (gpu_scene.cpp)
  bool usable = false;
  std::string unusableReason;  // empty when usable
};

struct ContextOptions {
  bool validation = false;
  std::string device;             // "" = best (discrete, integrated, then CPU), an index, or a name substring
  std::string pipelineCacheDir;   // "" = $MANYLIGHT_CACHE_DIR, else $XDG_CACHE_HOME/manylight, else ~/.cache/manylight
};

struct DeviceMemoryCounter {
  uint64_t current = 0;
  uint64_t peak = 0;
  void allocated(uint64_t bytes);
  void freed(uint64_t bytes);
  void resetPeak() { peak = current; }  // start measuring a new peak from what is allocated now
};

// Set 0's texel buffers by binding, over the scene's buffers: the BVH's nodes and triangles (bvh.glsl),
// then triangle shading (five words a triangle), vertices, materials and lights (scene_texels.glsl).
inline constexpr VkFormat kSceneTexelFormats[] = {VK_FORMAT_R32G32B32A32_UINT, VK_FORMAT_R32G32B32A32_UINT,
                                                  VK_FORMAT_R32_UINT,          VK_FORMAT_R32G32B32A32_UINT,
                                                  VK_FORMAT_R32G32B32A32_UINT, VK_FORMAT_R32G32B32A32_UINT};
inline constexpr uint32_t kSceneTexelBuffers = uint32_t(std::size(kSceneTexelFormats));

struct VulkanContext {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  VkCommandPool commandPool = VK_NULL_HANDLE;
  VkPipelineCache pipelineCache = VK_NULL_HANDLE;
  std::string pipelineCachePath;
  DeviceInfo info;
  VkPhysicalDeviceLimits limits{};
  VkPhysicalDeviceMemoryProperties memoryProperties{};
  bool validation = false;
  bool debugLabels = false;
  PFN_vkCmdBeginDebugUtilsLabelEXT cmdBeginLabel = nullptr;
  PFN_vkCmdEndDebugUtilsLabelEXT cmdEndLabel = nullptr;
  DeviceMemoryCounter memory;
  // The descriptor sets of every pipeline layout, each a few texel buffers (lavapipe fetches texels with
  // vector loads; see docs/lavapipe.md): set 0, the scene's BVH and shading data
  // (kSceneTexelFormats), one set per uploaded scene; set 1, a batch of shadow maps' depths (shadow_maps.glsl),
  // one set per ShadowMaps. Both allocated from `descriptorPool`.
  VkDescriptorSetLayout sceneSetLayout = VK_NULL_HANDLE;
  VkDescriptorSetLayout shadowMapSetLayout = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
  // Every queue submission, and every time the host waited for the device (a fence): what a render costs
  // in round trips (the stats report both).
  uint64_t submissions = 0;
  uint64_t hostWaits = 0;

  std::atomic<uint32_t> validationErrors{0};
  std::mutex messagesMutex;
  std::vector<std::string> validationMessages;  // errors and warnings, for tests to print

  ~VulkanContext();
};

// Throws std::runtime_error naming every device and why it was not taken when none fits.
std::unique_ptr<VulkanContext> createContext(const ContextOptions& options);

// All physical devices with their identity and whether this renderer can use them.
std::vector<DeviceInfo> listDevices(bool validation);

// Runs `record` in a one-off command buffer and waits for it (uploads, readbacks, clears).
void submitAndWait(VulkanContext& ctx, const std::function<void(VkCommandBuffer)>& record);
// Submits a recorded command buffer, signalling `fence` (unsignalled), and waits for it: every
// submission and host wait of the renderer goes through here and is counted.
void submitAndWait(VulkanContext& ctx, VkCommandBuffer cmd, VkFence fence);

// Saves the pipeline cache now (also done on destruction).
void savePipelineCache(VulkanContext& ctx);

}  // namespace manylight
