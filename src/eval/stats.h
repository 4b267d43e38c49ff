// --stats JSON: what ran, where, on what, and how long each named pass took.
#pragma once
#include <nlohmann/json.hpp>

#include "scene/gpu_scene.h"
#include "gpu/programs.h"
#include "render/render_output.h"
#include "gpu/vulkan_context.h"

namespace manylight {

nlohmann::json deviceJson(const DeviceInfo& device);
nlohmann::json sceneJson(const std::string& name, const GpuScene& scene);

// `settings` describes the method and its options; the rest is measured.
nlohmann::json renderStatsJson(const VulkanContext& ctx, const nlohmann::json& scene, const nlohmann::json& settings,
                               const RenderOutput& output, const PipelineLibrary& pipelines);

void writeJsonFile(const std::string& path, const nlohmann::json& value);

}  // namespace manylight
