// manylight: the command line. Exit codes: 0 done, 2 usage, scene or shader error, 3 device or Vulkan
// error (work too big for the device included), 4 the validation layer reported errors (with
// --validate), 1 anything else.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/auto/auto_method.h"
#include "eval/merge.h"
#include "eval/reference.h"
#include "eval/bench.h"
#include "render/cli_options.h"
#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "render/image.h"
#include "render/image_compare.h"
#include "render/many_light/instant_radiosity.h"
#include "render/methods.h"
#include "render/pt/path_tracer.h"
#include "eval/fma_peak.h"
#include "eval/ray_queries.h"
#include "scene/scene_features.h"
#include "eval/stats.h"
#include "gpu/subprocess.h"
#include "eval/sweep.h"
#include "gpu/vk_check.h"
#include "app/watch.h"

using namespace manylight;

namespace {

const OptionSpec kDeviceOption{"--device", "D", "", "device index or name substring (default: discrete, integrated, then CPU)"};
const OptionSpec kValidateOption{"--validate", "", "", "enable the Khronos validation layer; exit 4 on any validation error"};
const OptionSpec kShaderDirOption{"--shader-dir", "DIR", "",
                                  "compile the passes at run time from this shader folder (laid out as shaders/) "
                                  "instead of using the SPIR-V built in"};
const OptionSpec kHelpOption{"--help", "", "", "show this help", "-h"};
const OptionSpec kCameraOption{"--camera", "N", "", "index of the glTF camera to render through (default: the first in the scene)"};
const OptionSpec kAllowOutsideOption{"--allow-outside-files", "", "",
                                     "let buffer and image URIs name files outside the scene's folder"};

// render: the output options, then every method option (methods.h), then the device options.
std::vector<OptionSpec> renderOptions() {
  std::vector<OptionSpec> options = {{"--output", "OUT.exr", "", "output image (linear RGB float32 OpenEXR)", "-o"}};
  for (const OptionSpec& o : methodOptions()) options.push_back(o);
  for (const OptionSpec& o : std::vector<OptionSpec>{
           kCameraOption, kAllowOutsideOption, kShaderDirOption,
           {"--png", "PREVIEW.png", "", "also write an sRGB tone-mapped preview"},
           {"--stats", "STATS.json", "", "write timings, device and scene details as JSON"},
           kDeviceOption, kValidateOption, kHelpOption})
    options.push_back(o);
  return options;
}
const std::vector<OptionSpec> kRenderOptions = renderOptions();

const std::vector<OptionSpec> kRayBenchOptions = {
    {"--width", "W", "256", "camera rays: image width"},
    {"--height", "H", "256", "camera rays: image height"},
    {"--repeat", "N", "4", "trace every ray this many times"},
    kDeviceOption, kValidateOption, kHelpOption};

const std::vector<OptionSpec> kDevicesOptions = {kValidateOption, kHelpOption};

// explain reads the render options the plan reads (--lights, --light-model, --pilot-lights, ...).
const std::vector<OptionSpec> kExplainOptions = [] {
  std::vector<OptionSpec> options = methodOptions();
  for (const OptionSpec& o : {kCameraOption, kAllowOutsideOption, kDeviceOption, kValidateOption, kHelpOption})
    options.push_back(o);
  return options;
}();

const std::vector<OptionSpec> kBenchOptions = {
    {"--suite", "NAME", "standard", "which suite to run (see --list)"},
    {"--list", "", "", "list the suites and their cases"},
    {"--cases", "A,B,...", "", "run only these cases of the suite"},
    {"--repeat", "N", "5", "timed runs of every case"},
    {"--warmup", "N", "1", "untimed runs first (pipeline compiles, first-touch memory)"},
    {"--json", "OUT.json", "", "write every measurement as JSON"},
    kDeviceOption, kValidateOption, kHelpOption};

const std::vector<OptionSpec> kSweepOptions = {
    {"--out", "DIR", "", "where results.csv, results.json, sweep.png and sweep.svg go"},
    {"--reference", "REF.exr", "", "the reference image (default: render one with the path tracer)"},
    {"--reference-spp", "N", "1024", "samples per pixel of that reference"},
    {"--methods", "LIST", "pt,vpl,vpl-compensated", "comma-separated methods to sweep"},
    {"--budget", "SECONDS", "60", "a method's ladder stops after its first render slower than this"},
    {"--resume", "", "", "keep the rows DIR/results.json already has (same scene, size and reference)"},
    {"--progressive", "SECONDS", "", "also one progressive run per method, its first setting iterated this long"},
    {"--width", "W", "128", "image width"},
    {"--height", "H", "128", "image height"},
    kCameraOption, kAllowOutsideOption,
    kDeviceOption, kValidateOption, kHelpOption};

const std::vector<OptionSpec> kCompareOptions = {
    {"--json", "", "", "print the metrics as JSON"},
    {"--heatmap", "OUT.png", "", "write a false-colour image of |A - B| (max over channels)"},
    {"--heatmap-scale", "X", "", "difference that maps to white (default: the largest)"},
    {"--top", "N", "", "also list the N pixel channels that carry most of the relMSE, and their share of it"},
    kHelpOption};

const std::vector<OptionSpec> kReferenceOptions = {
    {"--output", "REF.exr", "", "the reference image, its estimated relMSE in its header", "-o"},
    {"--time", "SECONDS", "60", "wall time to spend"},
    {"--width", "W", "128", "image width"},
    {"--height", "H", "128", "image height"},
    {"--seed", "S", "1", "seed of its first iteration"},
    {"--png", "PREVIEW.png", "", "also write an sRGB tone-mapped preview"},
    kCameraOption, kAllowOutsideOption, kDeviceOption, kValidateOption, kHelpOption};

const std::vector<OptionSpec> kMergeOptions = {
    {"--output", "OUT.exr", "", "the merged image", "-o"},
    {"--png", "PREVIEW.png", "", "also write an sRGB tone-mapped preview"},
    kHelpOption};

void printUsage(FILE* out) {
  fprintf(out,
          "usage: manylight render SCENE.gltf -o OUT.exr [options]   render an image\n"
          "       manylight watch SCENE.gltf -o OUT.exr [options]    re-render when a shader or the scene changes\n"
          "       manylight explain SCENE.gltf [options]              the scene's facts, a pilot's and the automatic plan\n"
          "       manylight raybench SCENE.gltf [options]             measure BVH rays per second\n"
          "       manylight compare A.exr B.exr [--json] [--heatmap OUT.png] [--top N]  error of A against reference B\n"
          "       manylight merge A.exr B.exr ... -o OUT.exr           one image from independent renders (other seeds)\n"
          "       manylight reference SCENE.gltf -o REF.exr --time S   the best reference in S seconds, its error in its header\n"
          "       manylight sweep SCENE.gltf --out DIR [options]      error against time for every method\n"
          "       manylight bench [--suite NAME] [--list] [options]   the GPU-vendor benchmark\n"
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

void printMethodStats(const nlohmann::json& stats) {
  for (auto it = stats.begin(); it != stats.end(); ++it) fprintf(stderr, "  %-28s %s\n", it.key().c_str(), it.value().dump().c_str());
}

// Parses a command's options; prints the command's help and returns false when --help was given.
bool parseCommand(const std::vector<OptionSpec>& specs, const char* usage, int argc, char** argv, ParsedOptions& out) {
  out = parseOptions(specs, argc, argv, 2);
  if (!out.has("--help")) return true;
  printf("usage: %s\n%s", usage, formatHelp(specs).c_str());
  return false;
}

SceneLoadOptions sceneLoadOptions(const ParsedOptions& options) {
  SceneLoadOptions load;
  if (options.has("--camera")) load.camera = int(options.integer("--camera", 0, 1u << 20));
  load.allowOutsideFiles = options.has("--allow-outside-files");
  return load;
}

// An output is checked before any work: the file type its name says, and a folder that exists and can be
// written, so a render of many minutes does not end in a failed write.
void checkOutputFile(const std::string& path, const std::string& extension, const std::string& option) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(tolower(c));
  if (ext != extension) throw UsageError(option + " " + path + ": the file name must end in " + extension);
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!std::filesystem::is_directory(dir)) throw UsageError(option + " " + path + ": folder " + dir.string() + " does not exist");
  if (access(dir.c_str(), W_OK) != 0) throw UsageError(option + " " + path + ": folder " + dir.string() + " is not writable");
}

// The image -o names and its --png preview, checked before any work.
void checkImageOutputs(const ParsedOptions& options) {
  checkOutputFile(options.text("--output"), ".exr", "-o");
  if (options.has("--png")) checkOutputFile(options.text("--png"), ".png", "--png");
}

// What render and watch check before any work: one scene, an output, the method's options, the files.
std::string checkRenderOptions(const ParsedOptions& options, const char* command) {
  if (options.positional.size() != 1) throw UsageError(std::string(command) + " takes exactly one scene file");
  if (!options.has("--output")) throw UsageError(std::string(command) + " needs -o OUT.exr");
  std::string method = options.choice("--method", methodNames());
  // Before the (slow) scene load and device start.
  for (const std::string& warning : validateMethodOptions(method, options)) fprintf(stderr, "manylight: warning: %s\n", warning.c_str());
  checkImageOutputs(options);
  if (options.has("--stats")) checkOutputFile(options.text("--stats"), ".json", "--stats");
  return method;
}

// The EXR, and the PNG (each layer beside it: out.png -> out.compensation.png) and stats when asked for.
void writeRenderFiles(const ParsedOptions& options, const std::string& method, const Scene& scene,
                      const GpuScene& gpuScene, const VulkanContext& ctx, const PipelineLibrary& pipelines,
                      const MethodRun& run) {
  std::map<std::string, std::string> header = {
      {"manylight.method", run.settings.value("method", method)},  // the planned one under --method auto
      {"manylight.spp", std::to_string(run.output.samplesPerPixel)},
      {"manylight.renderTimeMs", std::to_string(run.output.wallMs)},
      {"manylight.scene", scene.name},
      {"manylight.device", ctx.info.name},
      {"manylight.settings", run.settings.dump()}};
  // A progressive render's own error estimate (two halves), which merge combines and compare reads.
  const nlohmann::json& progressive = run.output.methodStats.value("progressive", nlohmann::json::object());
  if (progressive.contains("estimated_rel_mse") && progressive["estimated_rel_mse"].is_number())
    header[kEstimatedRelMseAttribute] = formatEstimatedRelMse(progressive["estimated_rel_mse"].get<double>());
  writeExr(options.text("--output"), run.output.image, header, run.output.layers);
  if (options.has("--png")) {
    std::string png = options.text("--png");
    writePng(png, run.output.image);
    std::string stem = png.size() > 4 && png.substr(png.size() - 4) == ".png" ? png.substr(0, png.size() - 4) : png;
    for (const auto& [name, layer] : run.output.layers) writePng(stem + "." + name + ".png", layer);
  }
  if (options.has("--stats"))
    writeJsonFile(options.text("--stats"),
                  renderStatsJson(ctx, sceneJson(scene.name, gpuScene), run.settings, run.output, pipelines));
}

int renderCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kRenderOptions, "manylight render SCENE.gltf -o OUT.exr [options]", argc, argv, options)) return 0;
  std::string method = checkRenderOptions(options, "render");
  uint32_t width = options.integer("--width", 1, 16384), height = options.integer("--height", 1, 16384);

  Scene scene = loadGltf(options.positional[0], sceneLoadOptions(options));
  printWarnings(scene);
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx, options.has("--shader-dir") ? folderShaderSource(options.text("--shader-dir"))
                                                                : embeddedShaderSource());
  GpuScene gpuScene = uploadScene(*ctx, scene);
  MethodRun run = runMethod(method, options, *ctx, pipelines, gpuScene, width, height, progressBar());
  writeRenderFiles(options, method, scene, gpuScene, *ctx, pipelines, run);
  destroyGpuScene(*ctx, gpuScene);
  printRenderSummary(run.output, *ctx);
  printMethodStats(run.output.methodStats);
  return validationExit(*ctx, 0);
}

// watch: render's options; the shaders compile from --shader-dir, by default the source tree's shaders/.
int watchCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kRenderOptions, "manylight watch SCENE.gltf -o OUT.exr [render options] [--shader-dir DIR]", argc,
                    argv, options))
    return 0;
  WatchSession session;
  session.method = checkRenderOptions(options, "watch");
  session.width = options.integer("--width", 1, 16384);
  session.height = options.integer("--height", 1, 16384);
  session.shaderFolder = options.has("--shader-dir") ? options.text("--shader-dir") : MANYLIGHT_SOURCE_DIR "/shaders";
  if (!std::filesystem::is_directory(session.shaderFolder))
    throw UsageError("watch: shader folder " + session.shaderFolder.string() + " does not exist: give --shader-dir");
  session.scenePath = options.positional[0];
  session.load = sceneLoadOptions(options);
  Scene scene = loadGltf(options.positional[0], session.load);
  printWarnings(scene);
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx, folderShaderSource(session.shaderFolder.string()));
  session.ctx = ctx.get();
  session.pipelines = &pipelines;
  session.options = options;
  session.writeOutputs = [&](const Scene& s, const GpuScene& g, const MethodRun& run) {
    writeRenderFiles(options, session.method, s, g, *ctx, pipelines, run);
  };
  return validationExit(*ctx, watchLoop(session, std::move(scene)));
}

// explain: the scene's facts, the pilot's and the plan a render with these options would follow, without
// rendering. With --pilot-lights 0 the plan is the scene file's alone, and no device is opened.
int explainCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kExplainOptions, "manylight explain SCENE.gltf [render options]", argc, argv, options)) return 0;
  if (options.positional.size() != 1) throw UsageError("explain takes exactly one scene file");
  validateMethodOptions("auto", options);
  uint32_t width = options.integer("--width", 1, 16384), height = options.integer("--height", 1, 16384);
  Scene scene = loadGltf(options.positional[0], sceneLoadOptions(options));
  printWarnings(scene);
  SceneFeatures features = analyseScene(scene);
  printf("%s: %s\n", scene.name.c_str(), describeFeatures(features).c_str());
  if (options.integer("--pilot-lights", 0, 1u << 20) == 0) {
    PlanRequest request;
    request.lights = options.integer("--lights", 1, 1u << 24);
    printf("%s", describeAutoPlan(planRender(features, PilotFacts{}, request)).c_str());
    return 0;
  }
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  PilotFacts pilot;
  AutoPlan plan = decidePlan(options, *ctx, pipelines, gpuScene, width, height, pilot);
  printf("pilot: %llu light-path vertices in %.0f ms\n%s", (unsigned long long)pilot.paths.vertices, pilot.wallMs,
         describeAutoPlan(plan).c_str());
  destroyGpuScene(*ctx, gpuScene);
  return validationExit(*ctx, 0);
}

int rayBenchCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kRayBenchOptions, "manylight raybench SCENE.gltf [options]", argc, argv, options)) return 0;
  if (options.positional.size() != 1) throw UsageError("raybench takes exactly one scene file");
  uint32_t width = options.integer("--width", 1, 4096), height = options.integer("--height", 1, 4096);
  uint32_t repeat = options.integer("--repeat", 1, 1024);
  Scene scene = loadGltf(options.positional[0]);
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  printf("%s on %s (%zu triangles, BVH depth %u)\n", scene.name.c_str(), ctx->info.name.c_str(),
         gpuScene.summary.triangles, gpuScene.summary.bvhDepth);
  const double peakGflops = measureFmaPeakGflops(*ctx, pipelines);
  printf("  FMA peak %.1f GFLOP/s (fma_peak)\n", peakGflops);
  for (const auto& line : runRayBench(*ctx, pipelines, gpuScene, width, height, repeat))
    printf("  %-30s %9zu rays %9.1f ms  %8.2f Mrays/s  (%.1f nodes + %.1f triangles a ray: %.1f%% of the FMA peak)\n",
           line.kind.c_str(), line.rays, line.gpuMs, line.raysPerSecond * 1e-6, line.nodesPerRay, line.trianglesPerRay,
           100 * line.raysPerSecond * line.flopsPerRay / (peakGflops * 1e9));
  for (const auto& r : pipelines.compileRecords()) printf("  pipeline %-20s compiled in %.0f ms\n", r.name.c_str(), r.compileMs);
  destroyGpuScene(*ctx, gpuScene);
  return validationExit(*ctx, 0);
}

int compareCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kCompareOptions, "manylight compare A.exr B.exr [options]   (B is the reference)", argc, argv, options)) return 0;
  if (options.positional.size() != 2) throw UsageError("compare takes two EXR files: A and the reference B");
  std::map<std::string, std::string> referenceHeader;
  Image a = readExr(options.positional[0]), b = readExr(options.positional[1], &referenceHeader);
  ImageDifference d = compareImages(a, b);
  const std::string weakReference = referenceWarning(referenceHeader, d.relMse);
  if (!weakReference.empty()) fprintf(stderr, "warning: %s\n", weakReference.c_str());
  if (options.has("--heatmap"))
    writeDifferenceHeatmap(options.text("--heatmap"), a, b,
                           options.has("--heatmap-scale") ? options.number("--heatmap-scale", 1e-30, 1e30) : 0.0);
  auto ratio = [](double r) { return std::isfinite(r) ? nlohmann::json(r) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"rmse", d.rmse},
                      {"rel_mse", d.relMse},
                      {"rel_mse_epsilon", kRelMseEpsilon},
                      {"mean_ratio", {ratio(d.meanRatio[0]), ratio(d.meanRatio[1]), ratio(d.meanRatio[2])}},
                      {"max_abs_difference", d.maxAbsDifference},
                      {"max_abs_difference_pixel", {d.maxAbsDifferencePixel % a.width, d.maxAbsDifferencePixel / a.width}},
                      {"non_finite_pixels", d.nonFinitePixels}};
  std::vector<RelMseTerm> top;
  if (options.has("--top")) top = largestRelMseTerms(a, b, options.integer("--top", 1, 1u << 30));
  static const char* kChannels[] = {"r", "g", "b"};
  for (const RelMseTerm& t : top)
    j["largest_terms"].push_back({{"pixel", {t.pixel % a.width, t.pixel / a.width}}, {"channel", kChannels[t.channel]},
                                  {"a", t.a}, {"b", t.b}, {"share", t.share}});
  if (options.has("--json")) {
    printf("%s\n", j.dump(2).c_str());
  } else {
    printf("rmse %.6g  relMSE %.6g (epsilon %g)  mean ratio r %.4f g %.4f b %.4f  max |A-B| %.6g at (%zu, %zu)\n", d.rmse,
           d.relMse, kRelMseEpsilon, d.meanRatio[0], d.meanRatio[1], d.meanRatio[2], d.maxAbsDifference,
           d.maxAbsDifferencePixel % a.width, d.maxAbsDifferencePixel / a.width);
    if (d.nonFinitePixels) printf("warning: %zu non-finite pixels left out\n", d.nonFinitePixels);
    for (const RelMseTerm& t : top)
      printf("  (%zu, %zu) %s: A %.6g B %.6g, %.1f%% of the relMSE\n", t.pixel % a.width, t.pixel / a.width,
             kChannels[t.channel], t.a, t.b, 100 * t.share);
  }
  return 0;
}

// reference: the best unbiased image in the time given, with its estimated error (reference.h).
int referenceCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kReferenceOptions, "manylight reference SCENE.gltf -o REF.exr [--time SECONDS] [options]", argc, argv, options))
    return 0;
  if (options.positional.size() != 1) throw UsageError("reference takes exactly one scene file");
  if (!options.has("--output")) throw UsageError("reference needs -o REF.exr");
  checkImageOutputs(options);
  const double seconds = options.number("--time", 0.01, 1e7);
  const uint32_t width = options.integer("--width", 1, 16384), height = options.integer("--height", 1, 16384);
  Scene scene = loadGltf(options.positional[0], sceneLoadOptions(options));
  printWarnings(scene);
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  ReferenceRender ref = renderReference(*ctx, pipelines, gpuScene, width, height, seconds,
                                        options.integer("--seed", 0, UINT32_MAX),
                                        [](const std::string& s) { fprintf(stderr, "reference: %s\n", s.c_str()); });
  destroyGpuScene(*ctx, gpuScene);
  const std::string estimate = formatEstimatedRelMse(ref.estimatedRelMse);
  writeExr(options.text("--output"), ref.image,
           {{"manylight.method", ref.args},
            {"manylight.spp", std::to_string(ref.samplesPerPixel)},
            {"manylight.renderTimeMs", std::to_string(ref.wallMs)},
            {"manylight.scene", scene.name},
            {"manylight.device", ctx->info.name},
            {kEstimatedRelMseAttribute, estimate},
            {"manylight.settings", nlohmann::json({{"reference", ref.args}, {"seed", options.integer("--seed", 0, UINT32_MAX)},
                                                   {"iterations", ref.iterations}, {"candidates", ref.candidates}}).dump()}});
  if (options.has("--png")) writePng(options.text("--png"), ref.image);
  printf("reference: %s, %u iterations, %llu spp, %.1f s, estimated relMSE %s\n", ref.args.c_str(), ref.iterations,
         (unsigned long long)ref.samplesPerPixel, ref.wallMs / 1000, estimate.c_str());
  return validationExit(*ctx, 0);
}

// merge: the sample-weighted mean of independent renders of the same image (merge.h).
int mergeCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kMergeOptions, "manylight merge A.exr B.exr ... -o OUT.exr [--png PREVIEW.png]", argc, argv, options))
    return 0;
  if (!options.has("--output")) throw UsageError("merge needs -o OUT.exr");
  checkImageOutputs(options);
  std::vector<RenderFile> inputs;
  for (const std::string& path : options.positional) inputs.push_back(readRenderFile(path));
  RenderFile merged = mergeRenders(inputs);
  writeExr(options.text("--output"), merged.image, merged.attributes, merged.layers);
  if (options.has("--png")) writePng(options.text("--png"), merged.image);
  printf("merged %zu renders: %s spp, %s ms of rendering\n", inputs.size(), merged.attributes["manylight.spp"].c_str(),
         merged.attributes["manylight.renderTimeMs"].c_str());
  return 0;
}

int benchCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kBenchOptions, "manylight bench [options]", argc, argv, options)) return 0;
  if (options.has("--list")) {
    for (const BenchSuite& suite : benchSuites()) {
      printf("%s: %s\n", suite.name.c_str(), suite.description.c_str());
      for (const BenchCase& c : suite.cases) printf("  %-24s %-18s %s\n", c.name.c_str(), c.scene.c_str(), c.args.c_str());
    }
    return 0;
  }
  const BenchSuite suite = options.has("--cases") ? selectBenchCases(findBenchSuite(options.text("--suite")), options.text("--cases"))
                                                   : findBenchSuite(options.text("--suite"));
  uint32_t repeat = options.integer("--repeat", 1, 1000), warmup = options.integer("--warmup", 0, 100);
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx);
  nlohmann::json results = runBench(*ctx, pipelines, suite, repeat, warmup, [](const std::string& name) {
    fprintf(stderr, "bench: %s\n", name.c_str());
  });
  if (options.has("--json")) writeJsonFile(options.text("--json"), results);
  printf("%s on %s (%s), commit %s, %u runs after %u warm-up\n\n%s", suite.name.c_str(), ctx->info.name.c_str(),
         ctx->info.driverInfo.c_str(), buildCommit(), repeat, warmup, benchMarkdown(results).c_str());
  return validationExit(*ctx, 0);
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) items.push_back(item);
  return items;
}

namespace {

volatile std::sig_atomic_t sweepInterrupted = 0;
void onSweepInterrupt(int) { sweepInterrupted = 1; }
struct SweepInterrupted {};

// The rows of a sweep to resume: DIR/results.json, which must be of the same scene, size and reference.
nlohmann::json resumedRows(const std::string& dir, const std::string& scene, const SweepOptions& sweep,
                           const std::string& referencePath) {
  const std::string path = dir + "/results.json";
  std::ifstream in(path);
  if (!in) return nlohmann::json::array();
  nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded() || !doc.contains("results") || !doc["results"].is_array())
    throw UsageError("--resume: " + path + " is not a sweep's results.json");
  auto mismatch = [&](const std::string& what) {
    throw UsageError("--resume: " + path + " is of " + what + ": another sweep (use another --out)");
  };
  if (doc.value("scene", "") != scene) mismatch("scene " + doc.value("scene", std::string("?")));
  if (doc.value("width", 0u) != sweep.width || doc.value("height", 0u) != sweep.height) mismatch("another size");
  if (doc.value("reference", "") != referencePath) mismatch("reference " + doc.value("reference", std::string("?")));
  return doc["results"];
}

}  // namespace

int sweepCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kSweepOptions, "manylight sweep SCENE.gltf --out DIR [options]", argc, argv, options)) return 0;
  if (options.positional.size() != 1) throw UsageError("sweep takes exactly one scene file");
  if (!options.has("--out")) throw UsageError("sweep needs --out DIR");
  SweepOptions sweep;
  sweep.width = options.integer("--width", 1, 16384);
  sweep.height = options.integer("--height", 1, 16384);
  sweep.budgetSeconds = options.number("--budget", 0, 1e7);  // 0: every ladder stops after its first render
  if (options.has("--progressive")) sweep.progressiveSeconds = options.number("--progressive", 1e-3, 1e7);
  const std::vector<std::string> ladderNames = splitList(options.text("--methods"));
  std::vector<SweepSetting> ladder = sweepLadder(ladderNames);
  uint32_t referenceSpp = options.integer("--reference-spp", 1, 1u << 20);
  std::string dir = options.text("--out");
  std::filesystem::create_directories(dir);

  Scene scene = loadGltf(options.positional[0], sceneLoadOptions(options));
  printWarnings(scene);
  std::string referencePath = options.has("--reference") ? options.text("--reference") : dir + "/reference.exr";
  const bool resume = options.has("--resume");
  const nlohmann::json done = resume ? resumedRows(dir, scene.name, sweep, referencePath) : nlohmann::json::array();
  auto ctx = openDevice(options);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  Image reference;
  std::map<std::string, std::string> referenceHeader;
  if (!options.has("--reference") && !(resume && std::filesystem::exists(referencePath))) {
    fprintf(stderr, "sweep: no --reference given: rendering one with the path tracer, %u spp, into %s\n", referenceSpp,
            referencePath.c_str());
    PathTracerSettings pt;
    pt.samplesPerPixel = referenceSpp;
    pt.seed = 987654321;  // apart from the seeds of the ladder's renders
    reference = renderPathTraced(*ctx, pipelines, gpuScene, pt, sweep.width, sweep.height, progressBar()).image;
    writeExr(referencePath, reference, {{"manylight.method", "pt"}, {"manylight.spp", std::to_string(referenceSpp)}});
  } else {
    reference = readExr(referencePath, &referenceHeader);
    if (reference.width != sweep.width || reference.height != sweep.height)
      throw UsageError("--reference " + referencePath + " is " + std::to_string(reference.width) + "x" +
                       std::to_string(reference.height) + ", the sweep renders " + std::to_string(sweep.width) + "x" +
                       std::to_string(sweep.height) + " (set --width/--height)");
  }
  // The reference's own estimated relMSE (manylight reference writes it), for the plot and the crossings.
  const std::optional<double> ownError = estimatedRelMseOf(referenceHeader);
  const nlohmann::json referenceError = ownError ? nlohmann::json(*ownError) : nlohmann::json(nullptr);
  auto writeResults = [&](const nlohmann::json& rows) {
    nlohmann::json doc = {{"scene", scene.name}, {"width", sweep.width}, {"height", sweep.height},
                          {"reference", referencePath}, {"reference_estimated_rel_mse", referenceError},
                          {"rel_mse_epsilon", kRelMseEpsilon},
                          {"device", deviceJson(ctx->info)}, {"build", {{"commit", buildCommit()}}}, {"results", rows}};
    writeJsonFile(dir + "/results.json", doc);
    writeSweepCsv(dir + "/results.csv", rows);
  };
  // Debian's interpreter, where tools/install-deps.sh installs python3-matplotlib (another python3 earlier
  // on PATH, a pyenv one say, lacks it); MANYLIGHT_PYTHON overrides.
  const char* python = getenv("MANYLIGHT_PYTHON") ? getenv("MANYLIGHT_PYTHON") : "/usr/bin/python3";
  std::vector<std::string> plot = {python, std::string(MANYLIGHT_SOURCE_DIR) + "/tools/plot_sweep.py",
                                   dir + "/results.json", dir + "/sweep"};
  // Ctrl-C abandons the render in progress at its next submission; the rows measured are written already,
  // and are plotted before the sweep exits (130).
  std::signal(SIGINT, onSweepInterrupt);
  std::signal(SIGTERM, onSweepInterrupt);
  PassRunner::setInterruptCheck([] {
    if (sweepInterrupted) throw SweepInterrupted{};
  });
  nlohmann::json rows;
  try {
    auto log = [](const std::string& s) { fprintf(stderr, "sweep: %s\n", s.c_str()); };
    rows = runSweep(*ctx, pipelines, gpuScene, reference, ladder, sweep, log, done,
                    [&](const nlohmann::json& soFar) { writeResults(soFar); });
    if (sweep.progressiveSeconds > 0)
      runProgressiveCurves(*ctx, pipelines, gpuScene, reference, ladderNames, sweep, rows, log,
                           [&](const nlohmann::json& soFar) { writeResults(soFar); });
  } catch (const SweepInterrupted&) {
    PassRunner::setInterruptCheck({});
    destroyGpuScene(*ctx, gpuScene);
    fprintf(stderr, "sweep: interrupted; the rows measured are in %s/results.json (--resume goes on from them)\n", dir.c_str());
    if (std::filesystem::exists(dir + "/results.json")) runProgram(plot);
    return 130;
  }
  PassRunner::setInterruptCheck({});
  destroyGpuScene(*ctx, gpuScene);
  writeResults(rows);
  if (runProgram(plot) != 0)
    throw std::runtime_error("plotting failed (" + plot[0] + " " + plot[1] + "); results.csv and results.json are written");
  for (const auto& r : rows) {
    const std::string weak = referenceWarning(referenceHeader, r["rel_mse"].get<double>());
    if (!weak.empty())
      fprintf(stderr, "sweep: warning: %s: %s\n", (r["curve"].get<std::string>() + " " + r["label"].get<std::string>()).c_str(),
              weak.c_str());
  }
  printf("| curve | setting | wall s | GPU s | relMSE | RMSE |\n|---|---|---:|---:|---:|---:|\n");
  for (const auto& r : rows)
    printf("| %s | %s | %.2f | %.2f | %.4g | %.4g |\n", r["curve"].get<std::string>().c_str(),
           r["label"].get<std::string>().c_str(), r["wall_ms"].get<double>() / 1000, r["gpu_ms"].get<double>() / 1000,
           r["rel_mse"].get<double>(), r["rmse"].get<double>());
  return validationExit(*ctx, 0);
}

int devicesCommand(int argc, char** argv) {
  ParsedOptions options;
  if (!parseCommand(kDevicesOptions, "manylight devices", argc, argv, options)) return 0;
  for (const DeviceInfo& d : listDevices(options.has("--validate")))
    printf("[%u] %s (%s, vendor 0x%04x, device 0x%04x, driver %s %s; largest buffer %llu MiB, device-local heap %llu "
           "MiB, largest texel buffer %u texels)%s%s\n",
           d.index, d.name.c_str(), d.type.c_str(), d.vendorId, d.deviceId, d.driverName.c_str(), d.driverInfo.c_str(),
           (unsigned long long)(d.maxBufferBytes >> 20), (unsigned long long)(d.deviceLocalHeapBytes >> 20),
           d.maxTexelBufferElements,
           d.usable ? "" : ": passed over, ", d.unusableReason.c_str());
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
    if (command == "watch") return watchCommand(argc, argv);
    if (command == "explain") return explainCommand(argc, argv);
    if (command == "raybench") return rayBenchCommand(argc, argv);
    if (command == "devices") return devicesCommand(argc, argv);
    if (command == "compare") return compareCommand(argc, argv);
    if (command == "merge") return mergeCommand(argc, argv);
    if (command == "reference") return referenceCommand(argc, argv);
    if (command == "bench") return benchCommand(argc, argv);
    if (command == "sweep") return sweepCommand(argc, argv);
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
  } catch (const ShaderError& e) {
    fprintf(stderr, "manylight: shader error: %s\n", e.what());
    return 2;
  } catch (const VulkanError& e) {
    fprintf(stderr, "manylight: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fprintf(stderr, "manylight: error: %s\n", e.what());
    return 1;
  }
}
