// --stats JSON: what ran, where, on what, and how long each named pass took.
#pragma once
#include <nlohmann/json.hpp>

#include "gpu_scene.h"
#include "programs.h"
#include "render_output.h"
#include "vulkan_context.h"

namespace manylight {

nlohmann::json deviceJson(const DeviceInfo& device);
nlohmann::json sceneJson(const std::string& name, const GpuScene& scene);

// `settings` describes the method and its options; the rest is measured.
nlohmann::json renderStatsJson(const VulkanContext& ctx, const nlohmann::json& scene, const nlohmann::json& settings,
                               const RenderOutput& output, const PipelineLibrary& pipelines);

void writeJsonFile(const std::string& path, const nlohmann::json& value);

}  // namespace manylight
