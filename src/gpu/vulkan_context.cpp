#include "gpu/vulkan_context.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "gpu/vk_check.h"

namespace manylight {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* ctx = static_cast<VulkanContext*>(user);
  bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  if (error) ctx->validationErrors++;
  std::string message = std::string(error ? "validation error: " : "validation warning: ") + data->pMessage;
  fprintf(stderr, "%s\n", message.c_str());
  std::lock_guard lock(ctx->messagesMutex);
  ctx->validationMessages.push_back(std::move(message));
  return VK_FALSE;
}

bool hasLayer(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  for (auto& layer : layers)
    if (strcmp(layer.layerName, name) == 0) return true;
  return false;
}

bool hasInstanceExtension(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateInstanceExtensionProperties(nullptr, &count, extensions.data());
  for (auto& e : extensions)
    if (strcmp(e.extensionName, name) == 0) return true;
  return false;
}

VkDebugUtilsMessengerCreateInfoEXT messengerInfo(VulkanContext* ctx) {
  VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = onValidationMessage;
  info.pUserData = ctx;
  return info;
}

VkInstance createInstance(bool validation, VulkanContext* ctx) {
  if (validation && !hasLayer(kValidationLayer))
    throw std::runtime_error(std::string("validation requested but ") + kValidationLayer +
                             " is not installed (Debian: apt-get install vulkan-validationlayers)");
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "manylight";
  app.apiVersion = VK_API_VERSION_1_3;
  std::vector<const char*> layers, extensions;
  if (validation) layers.push_back(kValidationLayer);
  // Debug labels (a pass's name in a capture tool) whenever the loader offers them, not only under
  // validation, which brings the extension itself.
  if (validation || hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME))
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  info.enabledLayerCount = uint32_t(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VkDebugUtilsMessengerCreateInfoEXT debugInfo = messengerInfo(ctx);
  if (validation && ctx) info.pNext = &debugInfo;  // also reports errors of instance creation itself
  VkInstance instance;
  VK_CHECK(vkCreateInstance(&info, nullptr, &instance));
  return instance;
}

std::string hex(const uint8_t* bytes, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += digits[bytes[i] >> 4];
    s += digits[bytes[i] & 15];
  }
  return s;
}

const char* typeName(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

int typeRank(const std::string& type) {  // lower is preferred
  if (type == "discrete") return 0;
  if (type == "integrated") return 1;
  if (type == "virtual") return 2;
  if (type == "cpu") return 3;
  return 4;
}

// A compute queue family whose timestamps are valid, or UINT32_MAX.
uint32_t findComputeQueue(VkPhysicalDevice physical) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  for (uint32_t i = 0; i < count; ++i)
    if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && families[i].timestampValidBits > 0) return i;
  return UINT32_MAX;
}

bool hasDeviceExtension(VkPhysicalDevice physical, const char* name) {
  uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, extensions.data());
  for (auto& e : extensions)
    if (strcmp(e.extensionName, name) == 0) return true;
  return false;
}

DeviceInfo describeDevice(VkPhysicalDevice physical, uint32_t index) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceIDProperties ids{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES, &driver};
  VkPhysicalDeviceMaintenance3Properties maintenance3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES, &ids};
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES, &maintenance3};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &subgroup};
  vkGetPhysicalDeviceProperties(physical, &props.properties);
  // maxBufferSize is Vulkan 1.3 (maintenance4); before that only the allocation size bounds a buffer.
  VkPhysicalDeviceMaintenance4Properties maintenance4{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_4_PROPERTIES};
  if (props.properties.apiVersion >= VK_API_VERSION_1_3) {
    maintenance4.pNext = props.pNext;
    props.pNext = &maintenance4;
  }
  vkGetPhysicalDeviceProperties2(physical, &props);
  VkPhysicalDeviceMemoryProperties memory;
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  VkPhysicalDeviceVulkan12Features features12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &features12};
  bool hasAtomicFloat = hasDeviceExtension(physical, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
  if (hasAtomicFloat) features12.pNext = &atomicFloat;
  vkGetPhysicalDeviceFeatures2(physical, &features);

  DeviceInfo info;
  info.index = index;
  info.name = props.properties.deviceName;
  info.type = typeName(props.properties.deviceType);
  info.vendorId = props.properties.vendorID;
  info.deviceId = props.properties.deviceID;
  info.apiVersion = props.properties.apiVersion;
  info.driverVersion = props.properties.driverVersion;
  info.driverId = driver.driverID;
  info.driverName = driver.driverName;
  info.driverInfo = driver.driverInfo;
  info.deviceUuid = hex(ids.deviceUUID, VK_UUID_SIZE);
  info.driverUuid = hex(ids.driverUUID, VK_UUID_SIZE);
  info.maxBufferBytes = maintenance3.maxMemoryAllocationSize;
  if (maintenance4.maxBufferSize) info.maxBufferBytes = std::min<uint64_t>(info.maxBufferBytes, maintenance4.maxBufferSize);
  info.maxTexelBufferElements = props.properties.limits.maxTexelBufferElements;
  for (uint32_t h = 0; h < memory.memoryHeapCount; ++h)
    if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.deviceLocalHeapBytes = std::max<uint64_t>(info.deviceLocalHeapBytes, memory.memoryHeaps[h].size);

  std::vector<std::string> missing;
  if (props.properties.apiVersion < VK_API_VERSION_1_2) missing.push_back("Vulkan 1.2");
  if (!features.features.shaderInt64) missing.push_back("shaderInt64");
  if (!features12.bufferDeviceAddress) missing.push_back("bufferDeviceAddress");
  if (!features12.scalarBlockLayout) missing.push_back("scalarBlockLayout");
  const VkSubgroupFeatureFlags needed =
      VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT | VK_SUBGROUP_FEATURE_BALLOT_BIT;
  if (!(subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) || (subgroup.supportedOperations & needed) != needed)
    missing.push_back("subgroup arithmetic and ballot in compute");
  if (!atomicFloat.shaderBufferFloat32AtomicAdd) missing.push_back("float atomic add (VK_EXT_shader_atomic_float)");
  if (findComputeQueue(physical) == UINT32_MAX) missing.push_back("a compute queue with timestamps");
  info.usable = missing.empty();
  for (auto& m : missing) info.unusableReason += (info.unusableReason.empty() ? "lacks " : ", ") + m;
  return info;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  return devices;
}

bool isIndex(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

std::string lowercase(std::string s) {
  for (char& c : s) c = char(tolower(c));
  return s;
}

// Picks the device named by `selector`, or the best usable one; explains every rejection on failure.
uint32_t chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& selector) {
  std::ostringstream why;
  int best = -1;
  for (const DeviceInfo& d : devices) {
    bool named = selector.empty() || (isIndex(selector) ? std::to_string(d.index) == selector
                                                         : lowercase(d.name).find(lowercase(selector)) != std::string::npos);
    if (!named) {
      why << "\n  [" << d.index << "] " << d.name << ": does not match --device " << selector;
    } else if (!d.usable) {
      why << "\n  [" << d.index << "] " << d.name << ": " << d.unusableReason;
    } else if (best < 0 || typeRank(d.type) < typeRank(devices[best].type)) {
      best = int(d.index);
    }
  }
  if (best < 0)
    // A Vulkan error (exit 3, as docs/guide.md documents), not a usage one: the device list is the machine's.
    throw VulkanError(devices.empty() ? "no Vulkan device found (is mesa-vulkan-drivers installed?)"
                                      : "no usable Vulkan device:" + why.str(),
                      VK_ERROR_INITIALIZATION_FAILED);
  return uint32_t(best);
}

std::filesystem::path cacheDirectory(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (const char* env = getenv("MANYLIGHT_CACHE_DIR")) return env;
  if (const char* xdg = getenv("XDG_CACHE_HOME")) return std::filesystem::path(xdg) / "manylight";
  if (const char* home = getenv("HOME")) return std::filesystem::path(home) / ".cache" / "manylight";
  return std::filesystem::temp_directory_path() / "manylight-cache";
}

void createPipelineCache(VulkanContext& ctx, const std::string& configuredDir) {
  std::filesystem::path dir = cacheDirectory(configuredDir);
  ctx.pipelineCachePath = (dir / ("pipelines-" + ctx.info.deviceUuid + "-" + ctx.info.driverUuid + ".bin")).string();
  std::vector<char> data;
  if (std::ifstream in{ctx.pipelineCachePath, std::ios::binary}) data.assign(std::istreambuf_iterator<char>(in), {});
  VkPipelineCacheCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  info.initialDataSize = data.size();
  info.pInitialData = data.data();
  // A cache from another driver build is rejected by the driver's header check; then start empty.
  if (vkCreatePipelineCache(ctx.device, &info, nullptr, &ctx.pipelineCache) != VK_SUCCESS) {
    info.initialDataSize = 0;
    VK_CHECK(vkCreatePipelineCache(ctx.device, &info, nullptr, &ctx.pipelineCache));
  }
}

VkDescriptorSetLayout createTexelSetLayout(VulkanContext& ctx, uint32_t texelBuffers) {
  std::vector<VkDescriptorSetLayoutBinding> bindings(texelBuffers);
  for (uint32_t i = 0; i < texelBuffers; ++i)
    bindings[i] = {i, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  info.bindingCount = texelBuffers;
  info.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &info, nullptr, &layout));
  return layout;
}

// kMaxSets sets may exist at once (scenes uploaded and batches of shadow maps alive, together): each
// gives its set back when it goes.
void createDescriptorSets(VulkanContext& ctx) {
  constexpr uint32_t kMaxSets = 128;
  ctx.sceneSetLayout = createTexelSetLayout(ctx, kSceneTexelBuffers);
  ctx.shadowMapSetLayout = createTexelSetLayout(ctx, 1);
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSceneTexelBuffers * kMaxSets};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  poolInfo.maxSets = kMaxSets;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &size;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &ctx.descriptorPool));
}

void createDevice(VulkanContext& ctx) {
  ctx.queueFamily = findComputeQueue(ctx.physicalDevice);
  float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queueInfo.queueFamilyIndex = ctx.queueFamily;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;

  // Compensation paths that share a pixel add their VPL light to it with float atomics.
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  atomicFloat.shaderBufferFloat32AtomicAdd = VK_TRUE;
  VkPhysicalDeviceVulkan12Features features12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &atomicFloat};
  features12.bufferDeviceAddress = VK_TRUE;
  features12.scalarBlockLayout = VK_TRUE;
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &features12};
  features.features.shaderInt64 = VK_TRUE;
  const char* extensions[] = {VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME};

  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queueInfo;
  info.enabledExtensionCount = 1;
  info.ppEnabledExtensionNames = extensions;
  VK_CHECK(vkCreateDevice(ctx.physicalDevice, &info, nullptr, &ctx.device));
  vkGetDeviceQueue(ctx.device, ctx.queueFamily, 0, &ctx.queue);

  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = ctx.queueFamily;
  VK_CHECK(vkCreateCommandPool(ctx.device, &poolInfo, nullptr, &ctx.commandPool));

  createDescriptorSets(ctx);
}

}  // namespace

void DeviceMemoryCounter::allocated(uint64_t bytes) {
  current += bytes;
  if (current > peak) peak = current;
}

void DeviceMemoryCounter::freed(uint64_t bytes) { current -= bytes; }

std::vector<DeviceInfo> listDevices(bool validation) {
  VkInstance instance = createInstance(validation, nullptr);
  std::vector<DeviceInfo> result;
  auto devices = physicalDevices(instance);
  for (uint32_t i = 0; i < devices.size(); ++i) result.push_back(describeDevice(devices[i], i));
  vkDestroyInstance(instance, nullptr);
  return result;
}

std::unique_ptr<VulkanContext> createContext(const ContextOptions& options) {
  auto ctx = std::make_unique<VulkanContext>();
  ctx->validation = options.validation;
  ctx->instance = createInstance(options.validation, ctx.get());
  if (options.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(ctx->instance, "vkCreateDebugUtilsMessengerEXT"));
    VkDebugUtilsMessengerCreateInfoEXT info = messengerInfo(ctx.get());
    VK_CHECK(create(ctx->instance, &info, nullptr, &ctx->messenger));
  }
  ctx->cmdBeginLabel = reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(
      vkGetInstanceProcAddr(ctx->instance, "vkCmdBeginDebugUtilsLabelEXT"));
  ctx->cmdEndLabel = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(
      vkGetInstanceProcAddr(ctx->instance, "vkCmdEndDebugUtilsLabelEXT"));
  ctx->debugLabels = ctx->cmdBeginLabel && ctx->cmdEndLabel;
  auto devices = physicalDevices(ctx->instance);
  std::vector<DeviceInfo> infos;
  for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(describeDevice(devices[i], i));
  uint32_t chosen = chooseDevice(infos, options.device);
  ctx->physicalDevice = devices[chosen];
  ctx->info = infos[chosen];
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(ctx->physicalDevice, &props);
  ctx->limits = props.limits;
  vkGetPhysicalDeviceMemoryProperties(ctx->physicalDevice, &ctx->memoryProperties);
  createDevice(*ctx);
  createPipelineCache(*ctx, options.pipelineCacheDir);
  return ctx;
}

void savePipelineCache(VulkanContext& ctx) {
  if (!ctx.pipelineCache || ctx.pipelineCachePath.empty()) return;
  size_t size = 0;
  if (vkGetPipelineCacheData(ctx.device, ctx.pipelineCache, &size, nullptr) != VK_SUCCESS || size == 0) return;
  std::vector<char> data(size);
  if (vkGetPipelineCacheData(ctx.device, ctx.pipelineCache, &size, data.data()) != VK_SUCCESS) return;
  std::error_code ec;
  std::filesystem::path path(ctx.pipelineCachePath);
  std::filesystem::create_directories(path.parent_path(), ec);
  // Write then rename, so a concurrent reader (parallel tests) never sees half a file.
  std::filesystem::path temp = path.string() + ".tmp" + std::to_string(getpid());
  {
    std::ofstream out(temp, std::ios::binary);
    if (!out) return;  // an unwritable cache directory only costs compile time
    out.write(data.data(), std::streamsize(size));
  }
  std::filesystem::rename(temp, path, ec);
}

VulkanContext::~VulkanContext() {
  if (device) {
    vkDeviceWaitIdle(device);
    savePipelineCache(*this);
    if (pipelineCache) vkDestroyPipelineCache(device, pipelineCache, nullptr);
    if (commandPool) vkDestroyCommandPool(device, commandPool, nullptr);
    if (descriptorPool) vkDestroyDescriptorPool(device, descriptorPool, nullptr);
    for (VkDescriptorSetLayout layout : {sceneSetLayout, shadowMapSetLayout})
      if (layout) vkDestroyDescriptorSetLayout(device, layout, nullptr);
    vkDestroyDevice(device, nullptr);
  }
  if (messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    destroy(instance, messenger, nullptr);
  }
  if (instance) vkDestroyInstance(instance, nullptr);
}

void submitAndWait(VulkanContext& ctx, VkCommandBuffer cmd, VkFence fence) {
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  VK_CHECK(vkQueueSubmit(ctx.queue, 1, &submit, fence));
  ctx.submissions++;
  VK_CHECK(vkWaitForFences(ctx.device, 1, &fence, VK_TRUE, UINT64_MAX));
  ctx.hostWaits++;
}

void submitAndWait(VulkanContext& ctx, const std::function<void(VkCommandBuffer)>& record) {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = ctx.commandPool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd;
  VK_CHECK(vkAllocateCommandBuffers(ctx.device, &alloc, &cmd));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
  record(cmd);
  VK_CHECK(vkEndCommandBuffer(cmd));
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence;
  VK_CHECK(vkCreateFence(ctx.device, &fenceInfo, nullptr, &fence));
  submitAndWait(ctx, cmd, fence);
  vkDestroyFence(ctx.device, fence, nullptr);
  vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &cmd);
}

}  // namespace manylight
