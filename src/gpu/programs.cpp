#include "programs.h"

#include <chrono>
#include <span>

#include "vk_check.h"

namespace manylight {

const std::map<std::string, std::span<const uint32_t>>& embeddedShaders();  // generated

PipelineLibrary::~PipelineLibrary() {
  for (auto& [key, p] : pipelines_) vkDestroyPipeline(ctx_.device, p.pipeline, nullptr);
  for (auto& [name, p] : programs_) {
    vkDestroyPipelineLayout(ctx_.device, p->layout, nullptr);
    vkDestroyShaderModule(ctx_.device, p->module, nullptr);
  }
}

const Program& PipelineLibrary::program(const std::string& name) {
  if (auto it = programs_.find(name); it != programs_.end()) return *it->second;
  auto shader = embeddedShaders().find(name);
  if (shader == embeddedShaders().end()) throw std::runtime_error("no embedded shader named '" + name + "'");
  auto p = std::make_unique<Program>();
  p->name = name;
  p->reflection = reflectSpirv(shader->second);
  VkShaderModuleCreateInfo moduleInfo{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  moduleInfo.codeSize = shader->second.size_bytes();
  moduleInfo.pCode = shader->second.data();
  VK_CHECK(vkCreateShaderModule(ctx_.device, &moduleInfo, nullptr, &p->module));
  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, p->reflection.pushConstantBytes};
  VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layoutInfo.pushConstantRangeCount = range.size ? 1 : 0;
  layoutInfo.pPushConstantRanges = &range;
  VK_CHECK(vkCreatePipelineLayout(ctx_.device, &layoutInfo, nullptr, &p->layout));
  return *(programs_[name] = std::move(p));
}

const Pipeline& PipelineLibrary::get(const std::string& name, const std::vector<SpecConstant>& constants) {
  std::string key = name;
  for (auto& c : constants) key += ":" + std::to_string(c.id) + "=" + std::to_string(c.value);
  if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;

  const Program& prog = program(name);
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
  pipeline.maxGroupCount = ctx_.limits.maxComputeWorkGroupCount[0];
  auto start = std::chrono::steady_clock::now();
  VK_CHECK(vkCreateComputePipelines(ctx_.device, ctx_.pipelineCache, 1, &info, nullptr, &pipeline.pipeline));
  pipeline.compileMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  records_.push_back({key, pipeline.compileMs});
  return pipelines_[key] = pipeline;
}

void dispatchRaw(VkCommandBuffer cmd, const Pipeline& pipeline, uint32_t threadCount, const void* push, uint32_t pushBytes) {
  const Program& prog = *pipeline.program;
  if (pushBytes != prog.reflection.pushConstantBytes)
    throw std::logic_error("push constants for '" + prog.name + "' are " + std::to_string(pushBytes) +
                           " bytes but the shader declares " + std::to_string(prog.reflection.pushConstantBytes));
  uint32_t local = prog.reflection.localSize[0];
  uint32_t groups = (threadCount + local - 1) / local;
  if (groups == 0) return;
  if (groups > pipeline.maxGroupCount)  // a caller that forgot to split its work: a bug, not bad input
    throw std::logic_error("dispatch of '" + prog.name + "' needs " + std::to_string(groups) + " groups, more than the " +
                           std::to_string(pipeline.maxGroupCount) + " the device allows: split it");
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.pipeline);
  if (pushBytes) vkCmdPushConstants(cmd, prog.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
  vkCmdDispatch(cmd, groups, 1, 1);
}

}  // namespace manylight
