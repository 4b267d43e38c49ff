#include "eval/stats.h"

#include "eval/bench.h"

#include <fstream>

#include "shaders/many_light/vpl_types.h"

namespace manylight {

namespace {

// The specialization constants by name (scene_types.h, vpl_types.h): what the stats call a variant.
const char* specConstantName(uint32_t id) {
  switch (id) {
    case gpu::SPEC_SCENE_FEATURES: return "scene_features";
    case gpu::SPEC_VISIBILITY_MODE: return "visibility_mode";
    case gpu::SPEC_VPL_EMISSION_DIFFUSE: return "vpl_emission_diffuse";
    case gpu::SPEC_WEIGHTED_RECEIVERS: return "weighted_receivers";
    case gpu::SPEC_SPHERICAL_LIGHTS: return "spherical_lights";
    case gpu::SPEC_VSL_SAMPLES: return "vsl_samples";
    default: return nullptr;
  }
}

nlohmann::json variantJson(const std::vector<SpecConstant>& constants) {
  nlohmann::json variant = nlohmann::json::object();
  for (const SpecConstant& c : constants) {
    const char* name = specConstantName(c.id);
    const std::string key = name ? name : "constant_" + std::to_string(c.id);
    if (c.id == gpu::SPEC_SCENE_FEATURES) variant[key] = describeFeatureBits(c.value);
    else variant[key] = c.value;
  }
  return variant;
}

std::string versionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}
}  // namespace

nlohmann::json deviceJson(const DeviceInfo& d) {
  return {{"index", d.index},           {"name", d.name},
          {"type", d.type},             {"vendor_id", d.vendorId},
          {"device_id", d.deviceId},    {"api_version", versionString(d.apiVersion)},
          {"driver_version", d.driverVersion}, {"driver_id", d.driverId},
          {"driver_name", d.driverName}, {"driver_info", d.driverInfo},
          {"device_uuid", d.deviceUuid}, {"driver_uuid", d.driverUuid}};
}

nlohmann::json sceneJson(const std::string& name, const GpuScene& scene) {
  const SceneSummary& s = scene.summary;
  return {{"name", name},
          {"features", describeFeatures(scene.features)},
          {"shader_features", describeFeatureBits(scene.shaderFeatures)},
          {"triangles", s.triangles},
          {"vertices", s.vertices},
          {"materials", s.materials},
          {"textures", s.textures},
          {"lights", {{"emissive_triangles", s.emissiveTriangles}, {"punctual", s.punctualLights},
                      {"environment", s.environment.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.environment)}}},
          {"surface_area", s.surfaceArea},
          {"bvh", {{"nodes", s.bvhNodes}, {"depth", s.bvhDepth}, {"build_ms", s.bvhBuildMs}}},
          {"emitter_tree", {{"depth", s.emitterTreeDepth}, {"build_ms", s.emitterTreeBuildMs}}}};
}

nlohmann::json renderStatsJson(const VulkanContext& ctx, const nlohmann::json& scene, const nlohmann::json& settings,
                               const RenderOutput& out, const PipelineLibrary& pipelines) {
  nlohmann::json passes = nlohmann::json::array();
  double gpuTotal = 0;
  for (const PassTiming& p : out.passes) {
    passes.push_back({{"name", p.name}, {"gpu_ms", p.gpuMs}, {"submissions", p.submissions}, {"pieces", p.pieces}});
    gpuTotal += p.gpuMs;
  }
  nlohmann::json compiles = nlohmann::json::array();
  for (const auto& r : pipelines.compileRecords())
    compiles.push_back({{"pipeline", r.name}, {"pass", r.pass}, {"variant", variantJson(r.constants)}, {"ms", r.compileMs}});
  return {{"device", deviceJson(ctx.info)},
          {"build", {{"commit", buildCommit()}}},
          {"scene", scene},
          {"settings", settings},
          {"image", {{"width", out.image.width}, {"height", out.image.height}}},
          {"passes", passes},
          {"gpu_ms_total", gpuTotal},
          {"wall_ms", out.wallMs},
          {"submissions", out.submissions},
          {"host_waits", out.hostWaits},
          {"counters", out.counters},
          {"samples_per_pixel", out.samplesPerPixel},
          {"samples", out.samplesPerPixel * out.image.width * out.image.height},
          {"rays_traced", out.raysTraced},
          {"rays_per_second", gpuTotal > 0 ? out.raysTraced / (gpuTotal * 1e-3) : 0.0},  // over all passes' GPU time
          {"non_finite_samples", out.nonFiniteSamples},
          {"negative_samples", out.negativeSamples},
          {"peak_device_memory_bytes", ctx.memory.peak},
          {"method_stats", out.methodStats},
          {"pipeline_compiles", compiles},
          {"shader_source", pipelines.source().describe()}};
}

void writeJsonFile(const std::string& path, const nlohmann::json& value) {
  writeThroughTemporary(path, [&](const std::string& partial) {
    std::ofstream out(partial);
    out << value.dump(2) << "\n";
    out.close();
    if (!out) throw std::runtime_error(path + ": cannot write");
  });
}

}  // namespace manylight
