// render, watch and explain: a render of a scene with the render settings (render_settings.h), its files,
// and what it prints: the plan it runs, the options that did not apply, its passes and stats.
#include <filesystem>

#include "app/command_line.h"
#include "app/commands.h"
#include "app/watch.h"
#include "eval/reference.h"
#include "eval/stats.h"
#include "render/auto/decide_plan.h"
#include "render/image.h"
#include "render/methods/run_method.h"
#include "scene/gpu_scene.h"

namespace manylight {
namespace {

struct RenderCommand {
  static constexpr const char* kUsage = "manylight render SCENE.gltf -o OUT.exr [options]";
  OutputFiles output;
  RenderSettings render;
  SceneFileSettings scene;
  DeviceSettings device;
  HelpFlag help;
  std::string scenePath;  // the one word that is no option

  static const OptionTable<RenderCommand>& options() {
    static const OptionTable<RenderCommand> table = [] {
      OptionTable<RenderCommand> t =
          lift(&RenderCommand::output, OutputFiles::options("output image (linear RGB float32 OpenEXR)", true));
      append(t, lift(&RenderCommand::render, RenderSettings::options()));
      append(t, lift(&RenderCommand::scene, SceneFileSettings::options()));
      append(t, lift(&RenderCommand::device, DeviceSettings::options(true, true)));
      append(t, lift(&RenderCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

// A render command's words: its settings, the options given recorded in render.given, one scene file.
std::optional<RenderCommand> parseRenderCommand(const char* usage, const char* command, int argc, char** argv) {
  ArgumentList args;
  std::optional<RenderCommand> c = parseCommand(RenderCommand::options(), RenderCommand{}, usage, argc, argv, &args);
  if (!c) return c;
  if (args.positional.size() != 1) throw UsageError(std::string(command) + " takes exactly one scene file");
  recordGivenOptions(args, c->render);
  c->scenePath = args.positional[0];
  return c;
}

void printRenderSummary(const RenderOutput& out, const VulkanContext& ctx) {
  fprintf(stderr, "%s: %ux%u, %llu spp, %.1f ms wall\n", ctx.info.name.c_str(), out.image.width, out.image.height,
          (unsigned long long)out.samplesPerPixel, out.wallMs);
  for (const PassTiming& p : out.passes)
    fprintf(stderr, "  %-20s %10.2f ms GPU  (%u submissions)\n", p.name.c_str(), p.gpuMs, p.submissions);
  if (out.nonFiniteSamples)
    fprintf(stderr, "warning: %llu non-finite samples were dropped (not written into the image)\n",
            (unsigned long long)out.nonFiniteSamples);
  if (out.negativeSamples)
    fprintf(stderr, "warning: %llu samples had a negative channel\n", (unsigned long long)out.negativeSamples);
  const nlohmann::json compensation = out.methodStats.value("compensation", nlohmann::json::object());
  if (compensation.value("receiver_overflow", uint64_t(0)) > 0)
    fprintf(stderr,
            "warning: %llu compensation path vertices did not fit the receiver buffer: the clamped light they "
            "carry is missing from the image (a higher --clamp, or fewer --compensate-spp, needs fewer)\n",
            (unsigned long long)compensation["receiver_overflow"].get<uint64_t>());
}

void printMethodStats(const nlohmann::json& stats) {
  for (auto it = stats.begin(); it != stats.end(); ++it) fprintf(stderr, "  %-28s %s\n", it.key().c_str(), it.value().dump().c_str());
}

// The EXR, and the PNG (each layer beside it: out.png -> out.compensation.png) and stats when asked for.
void writeRenderFiles(const OutputFiles& files, const Scene& scene, const GpuScene& gpuScene, const VulkanContext& ctx,
                      const PipelineLibrary& pipelines, const MethodRun& run) {
  std::map<std::string, std::string> header = {
      {"manylight.method", methodName(run.ran.method)},  // the planned one under --method auto
      {"manylight.spp", std::to_string(run.output.samplesPerPixel)},
      {"manylight.renderTimeMs", std::to_string(run.output.wallMs)},
      {"manylight.scene", scene.name},
      {"manylight.device", ctx.info.name},
      {"manylight.settings", run.settings.dump()}};
  // A progressive render's own error estimate (two halves), which merge combines and compare reads.
  const nlohmann::json& progressive = run.output.methodStats.value("progressive", nlohmann::json::object());
  if (progressive.contains("estimated_rel_mse") && progressive["estimated_rel_mse"].is_number())
    header[kEstimatedRelMseAttribute] = formatEstimatedRelMse(progressive["estimated_rel_mse"].get<double>());
  writeExr(files.exr, run.output.image, header, run.output.layers);
  if (files.png) {
    const std::string& png = *files.png;
    writePng(png, run.output.image);
    std::string stem = png.size() > 4 && png.substr(png.size() - 4) == ".png" ? png.substr(0, png.size() - 4) : png;
    for (const auto& [name, layer] : run.output.layers) writePng(stem + "." + name + ".png", layer);
  }
  if (files.stats)
    writeJsonFile(*files.stats, renderStatsJson(ctx, sceneJson(scene.name, gpuScene), run.settings, run.output, pipelines));
}

// What a render prints before it starts: the settings it runs and the options given that do not apply.
// An explicit method's plan is known on the host; the automatic plan prints its own after the pilot.
void printPlan(const RenderSettings& settings, const Scene& scene) {
  if (settings.method == Method::Auto) return;
  const MethodPlan plan = planMethod(settings, analyseScene(scene));
  for (const std::string& w : plan.unused) fprintf(stderr, "manylight: warning: %s\n", w.c_str());
  fprintf(stderr, "render options: %s\n", formatRenderArguments(plan.settings, plan.read).c_str());
}

MethodCallbacks renderCallbacks() {
  MethodCallbacks callbacks;
  callbacks.progress = progressBar();
  callbacks.log = [](const std::string& text) { fprintf(stderr, "%s", text.c_str()); };
  return callbacks;
}

}  // namespace

int renderCommand(int argc, char** argv) {
  std::optional<RenderCommand> c = parseRenderCommand(RenderCommand::kUsage, "render", argc, argv);
  if (!c) return 0;
  checkOutputFiles(c->output, "render");
  Scene scene = loadGltf(c->scenePath, c->scene.load());
  printSceneNotes(scene);
  printPlan(c->render, scene);  // before the device: a contradiction is a usage error at once
  auto ctx = openDevice(c->device);
  PipelineLibrary pipelines(*ctx, c->device.shaderDir ? folderShaderSource(*c->device.shaderDir) : embeddedShaderSource());
  GpuScene gpuScene = uploadScene(*ctx, scene);
  MethodRun run = runMethod(c->render, *ctx, pipelines, gpuScene, renderCallbacks());
  writeRenderFiles(c->output, scene, gpuScene, *ctx, pipelines, run);
  destroyGpuScene(*ctx, gpuScene);
  printRenderSummary(run.output, *ctx);
  printMethodStats(run.output.methodStats);
  return validationExit(*ctx, 0);
}

// watch: render's options; the shaders compile from --shader-dir, by default the source tree's shaders/.
int watchCommand(int argc, char** argv) {
  std::optional<RenderCommand> c = parseRenderCommand(
      "manylight watch SCENE.gltf -o OUT.exr [render options] [--shader-dir DIR]", "watch", argc, argv);
  if (!c) return 0;
  checkOutputFiles(c->output, "watch");
  WatchSession session;
  session.settings = c->render;
  session.shaderFolder = c->device.shaderDir.value_or(MANYLIGHT_SOURCE_DIR "/shaders");
  if (!std::filesystem::is_directory(session.shaderFolder))
    throw UsageError("watch: shader folder " + session.shaderFolder.string() + " does not exist: give --shader-dir");
  session.scenePath = c->scenePath;
  session.load = c->scene.load();
  Scene scene = loadGltf(c->scenePath, session.load);
  printSceneNotes(scene);
  printPlan(c->render, scene);
  auto ctx = openDevice(c->device);
  PipelineLibrary pipelines(*ctx, folderShaderSource(session.shaderFolder.string()));
  session.ctx = ctx.get();
  session.pipelines = &pipelines;
  session.callbacks = renderCallbacks();
  session.callbacks.progress = {};  // watch prints a line a render
  session.writeOutputs = [&](const Scene& s, const GpuScene& g, const MethodRun& run) {
    writeRenderFiles(c->output, s, g, *ctx, pipelines, run);
  };
  return validationExit(*ctx, watchLoop(session, std::move(scene)));
}

namespace {

struct ExplainCommand {
  RenderSettings render;
  SceneFileSettings scene;
  DeviceSettings device;
  HelpFlag help;
  std::string scenePath;

  static const OptionTable<ExplainCommand>& options() {
    static const OptionTable<ExplainCommand> table = [] {
      OptionTable<ExplainCommand> t = lift(&ExplainCommand::render, RenderSettings::options());
      append(t, lift(&ExplainCommand::scene, SceneFileSettings::options()));
      append(t, lift(&ExplainCommand::device, DeviceSettings::options(true, false)));
      append(t, lift(&ExplainCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

void printMethodPlan(const MethodPlan& plan) {
  for (const std::string& w : plan.unused) printf("warning: %s\n", w.c_str());
  printf("stages: %s\n%srender options: %s\n", plan.stages.c_str(), plan.stageDetails.c_str(),
         formatRenderArguments(plan.settings, plan.read).c_str());
}

}  // namespace

// explain: the scene's facts, the pilot's and the plan a render with these options would follow, without
// rendering. With --pilot-lights 0 (or an explicit method) the plan is the scene file's alone, and no
// device is opened.
int explainCommand(int argc, char** argv) {
  ArgumentList args;
  std::optional<ExplainCommand> c = parseCommand(ExplainCommand::options(), ExplainCommand{},
                                                 "manylight explain SCENE.gltf [render options]", argc, argv, &args);
  if (!c) return 0;
  if (args.positional.size() != 1) throw UsageError("explain takes exactly one scene file");
  recordGivenOptions(args, c->render);
  Scene scene = loadGltf(args.positional[0], c->scene.load());
  printSceneNotes(scene);
  SceneFeatures features = analyseScene(scene);
  printf("%s: %s\n", scene.name.c_str(), describeFeatures(features).c_str());
  printf("camera: %s\n", describeCamera(scene).c_str());
  if (c->render.method != Method::Auto) {
    printMethodPlan(planMethod(c->render, features));
    return 0;
  }
  refuseAWindowToThePlan(c->render);
  AutoPlan plan;
  std::unique_ptr<VulkanContext> ctx;
  if (c->render.autoPlan.pilotLights == 0) {
    plan = planRender(features, PilotFacts{}, c->render);
  } else {
    ctx = openDevice(c->device);
    PipelineLibrary pipelines(*ctx);
    GpuScene gpuScene = uploadScene(*ctx, scene);
    PilotFacts pilot;
    plan = decidePlan(c->render, *ctx, pipelines, gpuScene, pilot);
    destroyGpuScene(*ctx, gpuScene);
    printf("pilot: %llu light-path vertices in %.0f ms\n", (unsigned long long)pilot.paths.vertices, pilot.wallMs);
  }
  const MethodPlan planned = planMethod(plan.settings, features);
  GroupsRead read = planned.read;
  read.insert(AutoPlanSettings::kGroup);
  printf("%s", describeAutoPlan(plan, planned.settings, planned.read).c_str());
  for (const std::string& w : unusedOptionWarnings(plan.settings, read, std::string("--method ") + methodName(plan.settings.method)))
    printf("warning: %s (the plan's method)\n", w.c_str());
  printf("stages: %s\n%s", planned.stages.c_str(), planned.stageDetails.c_str());
  return ctx ? validationExit(*ctx, 0) : 0;
}

}  // namespace manylight
