#include "gpu/programs.h"
#include "gpu/stopwatch.h"

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>

#include "shaders/lib/render_types.h"
#include "gpu/subprocess.h"
#include "gpu/vk_check.h"

namespace manylight {

const std::map<std::string, std::span<const uint32_t>>& embeddedShaders();  // generated

namespace {

class EmbeddedShaderSource : public ShaderSource {
 public:
  std::vector<uint32_t> spirv(const std::string& name) const override {
    auto shader = embeddedShaders().find(name);
    if (shader == embeddedShaders().end()) throw ShaderError("no embedded shader named '" + name + "'");
    return {shader->second.begin(), shader->second.end()};
  }
  std::string describe() const override { return "embedded"; }
};

// Runs glslangValidator on <folder>/**/<name>.comp, as the build does (cmake/EmbedShaders.cmake).
class FolderShaderSource : public ShaderSource {
 public:
  explicit FolderShaderSource(std::string folder) : folder_(std::move(folder)) {}

  std::vector<uint32_t> spirv(const std::string& name) const override {
    namespace fs = std::filesystem;
    fs::path source;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(folder_, ec); !ec && it != fs::recursive_directory_iterator(); ++it)
      if (it->path().filename() == name + ".comp") source = it->path();
    if (source.empty()) throw ShaderError(folder_ + ": no " + name + ".comp in the shader folder");
    fs::path out = fs::temp_directory_path() / ("manylight-" + std::to_string(getpid()) + "-" + name + ".spv");
    fs::path log = out.string() + ".log";
    std::vector<std::string> args = {MANYLIGHT_GLSLANG, "--quiet", "--target-env", "vulkan1.2",
                                     "-I" + folder_, "-o", out.string(), source.string()};
    int status = runProgram(args, log.string());
    std::ifstream logIn(log);
    std::string messages((std::istreambuf_iterator<char>(logIn)), {});
    fs::remove(log, ec);
    if (status != 0) {
      fs::remove(out, ec);
      throw ShaderError(source.string() + " does not compile:\n" + messages);
    }
    std::ifstream in(out, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    fs::remove(out, ec);
    if (bytes.empty() || bytes.size() % 4) throw ShaderError(source.string() + ": glslang wrote no SPIR-V");
    std::vector<uint32_t> words(bytes.size() / 4);
    memcpy(words.data(), bytes.data(), bytes.size());
    return words;
  }
  std::string describe() const override { return folder_; }

 private:
  std::string folder_;
};

}  // namespace

std::unique_ptr<ShaderSource> embeddedShaderSource() { return std::make_unique<EmbeddedShaderSource>(); }
std::unique_ptr<ShaderSource> folderShaderSource(const std::string& folder) {
  if (!std::filesystem::is_directory(folder)) throw ShaderError(folder + ": not a shader folder");
  return std::make_unique<FolderShaderSource>(folder);
}

PipelineLibrary::PipelineLibrary(VulkanContext& ctx, std::unique_ptr<ShaderSource> source)
    : ctx_(ctx), source_(std::move(source)), emptyTexels_(createBuffer(ctx, 16, "empty texels")),
      emptySceneSet_(ctx, ctx.sceneSetLayout, viewsOfOneBuffer(emptyTexels_, kSceneTexelFormats)),
      emptyShadowMapSet_(ctx, ctx.shadowMapSetLayout, {{&emptyTexels_, VK_FORMAT_R32_SFLOAT}}) {}

PipelineLibrary::~PipelineLibrary() { destroyAll(); }

void PipelineLibrary::destroyAll() {
  for (auto& [key, p] : pipelines_) vkDestroyPipeline(ctx_.device, p.pipeline, nullptr);
  for (auto& [name, p] : programs_) {
    vkDestroyPipelineLayout(ctx_.device, p->layout, nullptr);
    vkDestroyShaderModule(ctx_.device, p->module, nullptr);
  }
  pipelines_.clear();
  programs_.clear();
}

void PipelineLibrary::reload() {
  destroyAll();
  spirv_.clear();
  generation_++;
}

void PipelineLibrary::destroyPasses(const std::set<std::string>& names) {
  for (auto it = pipelines_.begin(); it != pipelines_.end();) {
    if (names.count(it->second.program->name)) {
      vkDestroyPipeline(ctx_.device, it->second.pipeline, nullptr);
      it = pipelines_.erase(it);
    } else {
      ++it;
    }
  }
  for (const std::string& name : names) {
    auto it = programs_.find(name);
    if (it == programs_.end()) continue;
    vkDestroyPipelineLayout(ctx_.device, it->second->layout, nullptr);
    vkDestroyShaderModule(ctx_.device, it->second->module, nullptr);
    programs_.erase(it);
  }
}

// Builds everything new before touching the old: a failure destroys what was built and leaves the library
// as it was.
void PipelineLibrary::replacePasses(std::map<std::string, std::vector<uint32_t>> code) {
  std::map<std::string, std::unique_ptr<Program>> programs;
  std::map<std::string, Pipeline> pipelines;
  auto destroyNew = [&] {
    for (auto& [key, p] : pipelines) vkDestroyPipeline(ctx_.device, p.pipeline, nullptr);
    for (auto& [name, p] : programs) {
      vkDestroyPipelineLayout(ctx_.device, p->layout, nullptr);
      vkDestroyShaderModule(ctx_.device, p->module, nullptr);
    }
  };
  try {
    for (auto& [name, words] : code) programs[name] = makeProgram(name, words);
    for (auto& [key, old] : pipelines_)
      if (auto p = programs.find(old.program->name); p != programs.end())
        pipelines[key] = makePipeline(*p->second, old.constants, key);
  } catch (...) {
    destroyNew();
    throw;
  }
  std::set<std::string> names;
  for (auto& [name, words] : code) names.insert(name);
  destroyPasses(names);
  generation_++;
  for (auto& [key, p] : pipelines) p.generation = generation_;
  for (auto& [name, words] : code) spirv_[name] = std::move(words);
  for (auto& [name, p] : programs) programs_[name] = std::move(p);
  pipelines_.merge(pipelines);
}

double PipelineLibrary::reloadPasses(const std::set<std::string>& names) {
  auto start = std::chrono::steady_clock::now();
  std::map<std::string, std::vector<uint32_t>> fresh;
  for (const std::string& name : names) fresh[name] = source_->spirv(name);  // ShaderError: nothing changed
  const double compileMs = millisecondsSince(start);
  std::map<std::string, std::vector<uint32_t>> before;
  for (const std::string& name : names)
    if (auto old = spirv_.find(name); old != spirv_.end()) before[name] = old->second;
  replacePasses(std::move(fresh));
  previous_ = std::move(before);
  return compileMs;
}

void PipelineLibrary::restorePreviousPasses() {
  replacePasses(std::move(previous_));
  previous_.clear();
}

std::unique_ptr<Program> PipelineLibrary::makeProgram(const std::string& name, const std::vector<uint32_t>& words) const {
  auto p = std::make_unique<Program>();
  p->name = name;
  p->reflection = reflectSpirv(words);
  VkShaderModuleCreateInfo moduleInfo{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  moduleInfo.codeSize = words.size() * sizeof(uint32_t);
  moduleInfo.pCode = words.data();
  VK_CHECK(vkCreateShaderModule(ctx_.device, &moduleInfo, nullptr, &p->module));
  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, p->reflection.pushConstantBytes};
  VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layoutInfo.pushConstantRangeCount = range.size ? 1 : 0;
  layoutInfo.pPushConstantRanges = &range;
  const VkDescriptorSetLayout sets[2] = {ctx_.sceneSetLayout, ctx_.shadowMapSetLayout};
  layoutInfo.setLayoutCount = 2;
  layoutInfo.pSetLayouts = sets;
  if (VkResult r = vkCreatePipelineLayout(ctx_.device, &layoutInfo, nullptr, &p->layout); r != VK_SUCCESS) {
    vkDestroyShaderModule(ctx_.device, p->module, nullptr);
    VK_CHECK(r);
  }
  return p;
}

const Program& PipelineLibrary::program(const std::string& name) {
  if (auto it = programs_.find(name); it != programs_.end()) return *it->second;
  auto known = spirv_.find(name);
  if (known == spirv_.end()) known = spirv_.emplace(name, source_->spirv(name)).first;
  return *(programs_[name] = makeProgram(name, known->second));
}

Pipeline PipelineLibrary::makePipeline(const Program& prog, const std::vector<SpecConstant>& constants,
                                       const std::string& key) {
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<uint32_t> values;
  for (auto& c : constants) {
    entries.push_back({c.id, uint32_t(values.size() * sizeof(uint32_t)), sizeof(uint32_t)});
    values.push_back(c.value);
  }
  VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(), values.size() * sizeof(uint32_t), values.data()};
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = prog.module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = constants.empty() ? nullptr : &spec;
  info.layout = prog.layout;

  Pipeline pipeline;
  pipeline.program = &prog;
  pipeline.generation = generation_;
  pipeline.maxGroupCount = ctx_.limits.maxComputeWorkGroupCount[0];
  pipeline.constants = constants;
  pipeline.emptySets = {emptySceneSet_.set(), emptyShadowMapSet_.set()};
  auto start = std::chrono::steady_clock::now();
  VK_CHECK(vkCreateComputePipelines(ctx_.device, ctx_.pipelineCache, 1, &info, nullptr, &pipeline.pipeline));
  pipeline.compileMs = millisecondsSince(start);
  records_.push_back({key, prog.name, constants, pipeline.compileMs});
  return pipeline;
}

const Pipeline& PipelineLibrary::get(const std::string& name, const std::vector<SpecConstant>& given) {
  std::vector<SpecConstant> constants = given;
  if (countWork_) constants.push_back({gpu::SPEC_COUNT_WORK, 1});
  std::string key = name;
  for (auto& c : constants) key += ":" + std::to_string(c.id) + "=" + std::to_string(c.value);
  if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;
  return pipelines_[key] = makePipeline(program(name), constants, key);
}

void dispatchRaw(VkCommandBuffer cmd, const Pipeline& pipeline, uint32_t threadCount, const void* push, uint32_t pushBytes,
                 const PassSets& sets) {
  const Program& prog = *pipeline.program;
  if (pushBytes != prog.reflection.pushConstantBytes)
    throw ShaderError("shader '" + prog.name + "' declares " + std::to_string(prog.reflection.pushConstantBytes) +
                      " bytes of push constants, the host passes " + std::to_string(pushBytes) +
                      ": the shader and the host's struct disagree");
  uint32_t local = prog.reflection.localSize[0];
  uint32_t groups = (threadCount + local - 1) / local;
  if (groups == 0) return;
  if (groups > pipeline.maxGroupCount)  // a caller that forgot to split its work: a bug, not bad input
    throw std::logic_error("dispatch of '" + prog.name + "' needs " + std::to_string(groups) + " groups, more than the " +
                           std::to_string(pipeline.maxGroupCount) + " the device allows: split it");
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.pipeline);
  // Bound at every dispatch: layouts whose push-constant ranges differ are not compatible for any set.
  const VkDescriptorSet bound[2] = {sets.scene ? sets.scene : pipeline.emptySets.scene,
                                     sets.shadowMaps ? sets.shadowMaps : pipeline.emptySets.shadowMaps};
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, prog.layout, 0, 2, bound, 0, nullptr);
  if (pushBytes) vkCmdPushConstants(cmd, prog.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
  vkCmdDispatch(cmd, groups, 1, 1);
}

}  // namespace manylight
