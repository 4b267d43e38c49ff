// Program = shader module + pipeline layout (push constants, and set 0: the BVH's texel buffers; every
// other buffer is reached through a device address). Pipeline = program + specialization constants,
// cached by the library.
#pragma once
#include <vulkan/vulkan.h>

#include <cassert>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "gpu/spirv_reflect.h"
#include "gpu/texel_buffer_set.h"
#include "gpu/vulkan_context.h"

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

// A shader that does not compile, or that does not match the host (its push-constant block): reported
// as an error naming the shader and where it came from, never an abort, so that a reload can go on.
struct ShaderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Where the SPIR-V of a pass comes from: the set embedded at build time (the default), or a shader
// folder compiled at run time with glslangValidator (`--shader-dir`: the seam hot reload plugs into).
class ShaderSource {
 public:
  virtual ~ShaderSource() = default;
  // The SPIR-V of pass `name` (a file stem); ShaderError with the compiler's message when there is none.
  virtual std::vector<uint32_t> spirv(const std::string& name) const = 0;
  virtual std::string describe() const = 0;  // "embedded" or the folder
};
std::unique_ptr<ShaderSource> embeddedShaderSource();
// `folder` is laid out as shaders/ is: <folder>/**/<name>.comp, headers in <folder>/lib.
std::unique_ptr<ShaderSource> folderShaderSource(const std::string& folder);

// The descriptor sets a pass reads (vulkan_context.h): set 0, the scene's texels (GpuScene::sceneTexels),
// for a shader that traces rays or shades; set 1, a batch of shadow maps' depths (ShadowMaps::set), for one that
// looks them up. A shader declares them with its headers (bvh.glsl, shadow_maps.glsl); the validation layer
// reports one that reads a set left unbound.
struct PassSets {
  PassSets(VkDescriptorSet sceneSet = VK_NULL_HANDLE, VkDescriptorSet shadowMapSet = VK_NULL_HANDLE)
      : scene(sceneSet), shadowMaps(shadowMapSet) {}
  VkDescriptorSet scene;
  VkDescriptorSet shadowMaps;
};

struct Pipeline {
  VkPipeline pipeline = VK_NULL_HANDLE;
  const Program* program = nullptr;
  uint64_t generation = 0;  // the library's generation it was made in (reload() starts a new one)
  double compileMs = 0;  // vkCreateComputePipelines wall time (the LLVM JIT on lavapipe)
  uint32_t maxGroupCount = 65535;  // the device's maxComputeWorkGroupCount[0]
  std::vector<SpecConstant> constants;  // what it was specialised with (a reload rebuilds the same variants)
  // Bound in place of a set the dispatch does not give: lavapipe reads the descriptors of every texel
  // buffer a shader declares, used or not (an unbound one crashed `--visibility ray`'s gather).
  PassSets emptySets;
};

struct PipelineCompileRecord {
  std::string name;  // the library's key: pass and constants, "gather_vpls:0=384:1=0"
  std::string pass;  // "gather_vpls"
  std::vector<SpecConstant> constants;  // the variant
  double compileMs;
};

// Owns every program and pipeline made from its shader source.
class PipelineLibrary {
 public:
  explicit PipelineLibrary(VulkanContext& ctx, std::unique_ptr<ShaderSource> source = embeddedShaderSource());
  ~PipelineLibrary();
  PipelineLibrary(const PipelineLibrary&) = delete;
  PipelineLibrary& operator=(const PipelineLibrary&) = delete;

  // The pipeline of shaders/**/<name>.comp with these specialization constants, compiled on first use.
  const Pipeline& get(const std::string& name, const std::vector<SpecConstant>& constants = {});
  const std::vector<PipelineCompileRecord>& compileRecords() const { return records_; }
  // While on, get() returns the variants that count their floating-point work (SPEC_COUNT_WORK,
  // render_types.h): bench's counting run. Other variants, compiled apart; every render has it off.
  void setCountWork(bool on) { countWork_ = on; }

  // Drops every program and pipeline: the next get() of each takes its SPIR-V from the source again,
  // in a new generation. The device must be idle (no recorded work may still use the old pipelines).
  void reload();
  // Hot reload of some passes: compiles each from the source and builds its program and every pipeline
  // variant it had, and only then replaces the old ones (ShaderError or VulkanError, with the library left
  // as it was, when any step fails), in a new generation. The device must be idle. Returns the glslang
  // time; the pipelines' creation is in compileRecords(), as always.
  double reloadPasses(const std::set<std::string>& names);
  // Back to the SPIR-V the passes had before the last reloadPasses (their last good one): for a new
  // shader that compiled but failed in use (a push-constant block the host does not pass).
  void restorePreviousPasses();
  uint64_t generation() const { return generation_; }
  bool holds(const std::string& name) const { return spirv_.count(name) > 0; }  // compiled before
  const ShaderSource& source() const { return *source_; }

 private:
  const Program& program(const std::string& name);
  void destroyAll();
  void destroyPasses(const std::set<std::string>& names);
  std::unique_ptr<Program> makeProgram(const std::string& name, const std::vector<uint32_t>& words) const;
  Pipeline makePipeline(const Program& program, const std::vector<SpecConstant>& constants, const std::string& key);
  void replacePasses(std::map<std::string, std::vector<uint32_t>> code);
  VulkanContext& ctx_;
  std::unique_ptr<ShaderSource> source_;
  // Sets of the right layouts over one texel of nothing (Pipeline::emptySets).
  Buffer emptyTexels_;
  TexelBufferSet emptySceneSet_, emptyShadowMapSet_;
  uint64_t generation_ = 0;
  bool countWork_ = false;
  std::map<std::string, std::unique_ptr<Program>> programs_;
  std::map<std::string, std::vector<uint32_t>> spirv_;     // what each program was made from
  std::map<std::string, std::vector<uint32_t>> previous_;  // before the last reloadPasses
  std::map<std::string, Pipeline> pipelines_;
  std::vector<PipelineCompileRecord> records_;
};

void dispatchRaw(VkCommandBuffer cmd, const Pipeline& pipeline, uint32_t threadCount, const void* push, uint32_t pushBytes,
                 const PassSets& sets);

// Dispatches ceil(threadCount / localSize.x) groups. The push-constant struct must be exactly the
// block the shader declares (reflected), which catches a shader and host struct drifting apart.
template <class Push>
void dispatch(VkCommandBuffer cmd, const Pipeline& pipeline, uint32_t threadCount, const Push& push,
              const PassSets& sets = {}) {
  dispatchRaw(cmd, pipeline, threadCount, &push, sizeof(Push), sets);
}

}  // namespace manylight
