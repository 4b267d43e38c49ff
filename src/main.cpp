// manylight: the command line. Exit codes: 0 done, 2 usage or scene error, 3 device or Vulkan error,
// 4 the validation layer reported errors (with --validate), 1 anything else.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "cli_options.h"
#include "gltf_loader.h"
#include "gpu_scene.h"
#include "image.h"
#include "path_tracer.h"
#include "ray_queries.h"
#include "stats.h"
#include "vk_check.h"

using namespace manylight;

namespace {

const OptionSpec kDeviceOption{"--device", "D", "", "device index or name substring (default: discrete, integrated, then CPU)"};
const OptionSpec kValidateOption{"--validate", "", "", "enable the Khronos validation layer; exit 4 on any validation error"};
const OptionSpec kHelpOption{"--help", "", "", "show this help", "-h"};

const std::vector<OptionSpec> kRenderOptions = {
    {"--output", "OUT.exr", "", "output image (linear RGB float32 OpenEXR)", "-o"},
    {"--method", "NAME", "pt", "rendering method: pt (reference path tracer)"},
    {"--spp", "N", "64", "samples per pixel"},
    {"--width", "W", "512", "image width in pixels"},
    {"--height", "H", "512", "image height in pixels"},
    {"--seed", "S", "1", "seed of the per-pixel random sequences"},
    {"--max-depth", "N", "0", "maximum path segments from the camera; 0 = unlimited (Russian roulette)"},
    {"--camera", "N", "", "index of the glTF camera to render through (default: the first in the scene)"},
    {"--png", "PREVIEW.png", "", "also write an sRGB tone-mapped preview"},
    {"--stats", "STATS.json", "", "write timings, device and scene details as JSON"},
    kDeviceOption, kValidateOption, kHelpOption};

const std::vector<OptionSpec> kRayBenchOptions = {
    {"--width", "W", "256", "camera rays: image width"},
    {"--height", "H", "256", "camera rays: image height"},
    {"--repeat", "N", "4", "trace every ray this many times"},
    kDeviceOption, kValidateOption, kHelpOption};

const std::vector<OptionSpec> kDevicesOptions = {kValidateOption, kHelpOption};

void printUsage(FILE* out) {
  fprintf(out,
          "usage: manylight render SCENE.gltf -o OUT.exr [options]   render an image\n"
          "       manylight raybench SCENE.gltf [options]             measure BVH rays per second\n"
          "       manylight devices                                   list Vulkan devices\n"
          "       manylight COMMAND --help                            options of a command\n");
}

// A progress bar on a terminal; nothing when stderr is a file or pipe.
ProgressFn progressBar() {
  if (!isatty(STDERR_FILENO)) return {};
  return [](double fraction) {
    int filled = int(fraction * 40);
    fprintf(stderr, "\r[%s%s] %5.1f%%", std::string(filled, '#').c_str(), std::string(40 - filled, ' ').c_str(),
            fraction * 100);
    if (fraction >= 1) fprintf(stderr, "\n");
    fflush(stderr);
  };
}

std::unique_ptr<VulkanContext> openDevice(const ParsedOptions& options) {
  ContextOptions co;
  co.validation = options.has("--validate");
  co.device = options.text("--device");
  return createContext(co);
}

int validationExit(const VulkanContext& ctx, int code) {
  if (ctx.validationErrors > 0) {
    fprintf(stderr, "error: the validation layer reported %u error(s)\n", ctx.validationErrors.load());
    return 4;
  }
  return code;
}

void printWarnings(const Scene& scene) {
  for (const auto& w : scene.warnings) fprintf(stderr, "warning: %s: %s\n", scene.name.c_str(), w.c_str());
}

void printRenderSummary(const RenderOutput& out, const VulkanContext& ctx) {
  fprintf(stderr, "%s: %ux%u, %llu spp, %.1f ms wall\n", ctx.info.name.c_str(), out.image.width, out.image.height,
          (unsigned long long)out.samplesPerPixel, out.wallMs);
  for (const PassTiming& p : out.passes)
    fprintf(stderr, "  %-16s %10.2f ms GPU  (%u submissions)\n", p.name.c_str(), p.gpuMs, p.submissions);
  if (out.nonFiniteSamples)
    fprintf(stderr, "warning: %llu non-finite samples were dropped (not written into the image)\n",
            (unsigned long long)out.nonFiniteSamples);
  if (out.negativeSamples)
    fprintf(stderr, "warning: %llu samples had a negative channel\n", (unsigned long long)out.negativeSamples);
}

int renderCommand(int argc, char** argv) {
  ParsedOptions options = parseOptions(kRenderOptions, argc, argv, 2);
  if (options.has("--help")) {
    printf("usage: manylight render SCENE.gltf -o OUT.exr [options]\n%s", formatHelp(kRenderOptions).c_str());
    return 0;
  }
  if (options.positional.size() != 1) throw UsageError("render takes exactly one scene file");
  if (!options.has("--output")) throw UsageError("render needs -o OUT.exr");
  if (options.text("--method") != "pt") throw UsageError("--method: unknown method '" + options.text("--method") + "' (available: pt)");
  PathTracerSettings settings;
  settings.samplesPerPixel = options.integer("--spp", 1, 1u << 20);
  settings.seed = options.integer("--seed", 0, UINT32_MAX);
  settings.maxDepth = options.integer("--max-depth", 0, 1024);
  uint32_t width = options.integer("--width", 1, 16384), height = options.integer("--height", 1, 16384);
  SceneLoadOptions loadOptions;
  if (options.has("--camera")) loadOptions.camera = int(options.integer("--camera", 0, 1u << 20));

  Scene scene = loadGltf(options.positional[0], loadOptions);
  printWarnings(scene);
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  RenderOutput out = renderPathTraced(*ctx, pipelines, gpuScene, settings, width, height, progressBar());
  destroyGpuScene(*ctx, gpuScene);

  writeExr(options.text("--output"), out.image,
           {{"manylight.method", "pt"},
            {"manylight.spp", std::to_string(settings.samplesPerPixel)},
            {"manylight.renderTimeMs", std::to_string(out.wallMs)},
            {"manylight.scene", scene.name},
            {"manylight.device", ctx->info.name}});
  if (options.has("--png")) writePng(options.text("--png"), out.image);
  if (options.has("--stats")) {
    nlohmann::json settingsJson = {{"method", "pt"}, {"spp", settings.samplesPerPixel}, {"seed", settings.seed},
                                   {"max_depth", settings.maxDepth}, {"roulette_depth", settings.rouletteDepth}};
    writeJsonFile(options.text("--stats"),
                  renderStatsJson(*ctx, sceneJson(scene.name, gpuScene.summary), settingsJson, out, pipelines));
  }
  printRenderSummary(out, *ctx);
  return validationExit(*ctx, 0);
}

int rayBenchCommand(int argc, char** argv) {
  ParsedOptions options = parseOptions(kRayBenchOptions, argc, argv, 2);
  if (options.has("--help")) {
    printf("usage: manylight raybench SCENE.gltf [options]\n%s", formatHelp(kRayBenchOptions).c_str());
    return 0;
  }
  if (options.positional.size() != 1) throw UsageError("raybench takes exactly one scene file");
  uint32_t width = options.integer("--width", 1, 4096), height = options.integer("--height", 1, 4096);
  uint32_t repeat = options.integer("--repeat", 1, 1024);
  Scene scene = loadGltf(options.positional[0]);
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  printf("%s on %s (%zu triangles, BVH depth %u)\n", scene.name.c_str(), ctx->info.name.c_str(),
         gpuScene.summary.triangles, gpuScene.summary.bvhDepth);
  for (const auto& line : runRayBench(*ctx, pipelines, gpuScene, width, height, repeat))
    printf("  %-30s %9zu rays %9.1f ms  %8.2f Mrays/s\n", line.kind.c_str(), line.rays, line.gpuMs, line.raysPerSecond * 1e-6);
  for (const auto& r : pipelines.compileRecords()) printf("  pipeline %-20s compiled in %.0f ms\n", r.name.c_str(), r.compileMs);
  destroyGpuScene(*ctx, gpuScene);
  return validationExit(*ctx, 0);
}

int devicesCommand(int argc, char** argv) {
  ParsedOptions options = parseOptions(kDevicesOptions, argc, argv, 2);
  if (options.has("--help")) {
    printf("usage: manylight devices\n%s", formatHelp(kDevicesOptions).c_str());
    return 0;
  }
  for (const DeviceInfo& d : listDevices(options.has("--validate")))
    printf("[%u] %s (%s, vendor 0x%04x, device 0x%04x, driver %s %s)%s%s\n", d.index, d.name.c_str(), d.type.c_str(),
           d.vendorId, d.deviceId, d.driverName.c_str(), d.driverInfo.c_str(), d.usable ? "" : ": passed over, ",
           d.unusableReason.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    printUsage(stderr);
    return 2;
  }
  std::string command = argv[1];
  try {
    if (command == "render") return renderCommand(argc, argv);
    if (command == "raybench") return rayBenchCommand(argc, argv);
    if (command == "devices") return devicesCommand(argc, argv);
    if (command == "--help" || command == "-h" || command == "help") {
      printUsage(stdout);
      return 0;
    }
    throw UsageError("unknown command '" + command + "'");
  } catch (const UsageError& e) {
    fprintf(stderr, "manylight: %s\n", e.what());
    return 2;
  } catch (const SceneError& e) {
    fprintf(stderr, "manylight: scene error: %s\n", e.what());
    return 2;
  } catch (const VulkanError& e) {
    fprintf(stderr, "manylight: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fprintf(stderr, "manylight: error: %s\n", e.what());
    return 1;
  }
}
