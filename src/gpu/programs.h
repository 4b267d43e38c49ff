// Program = shader module + pipeline layout (push constants only: every buffer is reached through a
// device address). Pipeline = program + specialization constants, cached by the library.
#pragma once
#include <vulkan/vulkan.h>

#include <cassert>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "spirv_reflect.h"
#include "vulkan_context.h"

namespace manylight {

struct SpecConstant {
  uint32_t id;
  uint32_t value;
};

struct Program {
  std::string name;  // the shader's file stem, e.g. "trace_paths"
  VkShaderModule module = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  ShaderReflection reflection;
};

struct Pipeline {
  VkPipeline pipeline = VK_NULL_HANDLE;
  const Program* program = nullptr;
  double compileMs = 0;  // vkCreateComputePipelines wall time (the LLVM JIT on lavapipe)
  uint32_t maxGroupCount = 65535;  // the device's maxComputeWorkGroupCount[0]
};

struct PipelineCompileRecord {
  std::string name;
  double compileMs;
};

// Owns every program and pipeline made from the embedded SPIR-V.
class PipelineLibrary {
 public:
  explicit PipelineLibrary(VulkanContext& ctx) : ctx_(ctx) {}
  ~PipelineLibrary();
  PipelineLibrary(const PipelineLibrary&) = delete;
  PipelineLibrary& operator=(const PipelineLibrary&) = delete;

  // The pipeline of shaders/**/<name>.comp with these specialization constants, compiled on first use.
  const Pipeline& get(const std::string& name, const std::vector<SpecConstant>& constants = {});
  const std::vector<PipelineCompileRecord>& compileRecords() const { return records_; }

 private:
  const Program& program(const std::string& name);
  VulkanContext& ctx_;
  std::map<std::string, std::unique_ptr<Program>> programs_;
  std::map<std::string, Pipeline> pipelines_;
  std::vector<PipelineCompileRecord> records_;
};

void dispatchRaw(VkCommandBuffer cmd, const Pipeline& pipeline, uint32_t threadCount, const void* push, uint32_t pushBytes);

// Dispatches ceil(threadCount / localSize.x) groups. The push-constant struct must be exactly the
// block the shader declares (reflected), which catches a shader and host struct drifting apart.
template <class Push>
void dispatch(VkCommandBuffer cmd, const Pipeline& pipeline, uint32_t threadCount, const Push& push) {
  dispatchRaw(cmd, pipeline, threadCount, &push, sizeof(Push));
}

}  // namespace manylight
