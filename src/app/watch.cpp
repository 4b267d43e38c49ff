#include "app/watch.h"
#include "gpu/stopwatch.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>

#include "app/file_watcher.h"
#include "scene/gpu_scene.h"
#include "gpu/pass_runner.h"
#include "gpu/shader_includes.h"
#include "gpu/vk_check.h"

namespace manylight {
namespace fs = std::filesystem;
namespace {

std::atomic<bool> stopRequested{false};
void onInterrupt(int) { stopRequested = true; }

// Thrown from the runner's interrupt check when a file changed during a render.
struct RenderAbandoned {};

constexpr int kQuietMs = 150;
const std::string kFirstRender = "first render";  // an editor's burst of writes within this is one change

bool isShaderFile(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".comp" || ext == ".glsl" || ext == ".h";
}

std::string joined(const std::set<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "nothing" : out;
}

class Watcher {
 public:
  Watcher(WatchSession& session, Scene scene)
      : s_(session), scene_(std::move(scene)), graph_(scanShaderFolder(session.shaderFolder)),
        sceneFile_(fs::weakly_canonical(session.scenePath)) {
    files_.watch(session.shaderFolder, true);
    files_.watch(sceneFile_.parent_path(), false);
    gpuScene_ = uploadScene(*s_.ctx, scene_);
  }
  ~Watcher() {
    vkDeviceWaitIdle(s_.ctx->device);
    if (gpuScene_) destroyGpuScene(*s_.ctx, *gpuScene_);
  }

  void run() {
    recordsMark_ = s_.pipelines->compileRecords().size();
    render(kFirstRender, std::chrono::steady_clock::now());
    while (!stopRequested) {
      std::set<fs::path> changed = files_.wait(kQuietMs, stopRequested);
      if (stopRequested) break;
      auto start = std::chrono::steady_clock::now();
      recordsMark_ = s_.pipelines->compileRecords().size();  // the reload rebuilds pipelines before the render
      bool sceneChanged = false, shaderChanged = false;
      for (const fs::path& file : changed) {
        if (isSceneFile(file)) sceneChanged = true;
        if (isShaderFile(file)) shaderChanged = true;
      }
      if (shaderChanged) {
        graph_ = scanShaderFolder(s_.shaderFolder);  // a new #include changes the graph
        for (const fs::path& file : changed)
          if (isShaderFile(file))
            for (const std::string& pass : passesReading(graph_, file)) pendingPasses_.insert(pass);
      }
      // An editor's temporary file, say; but a render abandoned for a change is always done again.
      if (!sceneChanged && !shaderChanged && !abandoned_) continue;
      std::set<std::string> recompiled;
      if (!pendingPasses_.empty() && !reloadShaders(recompiled)) continue;
      if (sceneChanged && !reloadScene()) continue;
      render(sceneChanged       ? "scene reloaded"
             : shaderChanged    ? "recompiled " + joined(recompiled)
                                : "render again", start);
    }
  }

 private:
  // Compiles the changed passes that the library holds (others compile on first use) into `recompiled`;
  // false on an error, which is printed (glslang's file:line: message, naming the included header where
  // the error is in one) with the last good pipelines kept: the passes stay pending until they compile.
  bool reloadShaders(std::set<std::string>& recompiled) {
    for (const std::string& p : pendingPasses_)
      if (s_.pipelines->holds(p)) recompiled.insert(p);
    try {
      compileMs_ = s_.pipelines->reloadPasses(recompiled);
      pendingPasses_.clear();
      return true;
    } catch (const ShaderError& e) {
      fprintf(stderr, "watch: shader error, keeping the last good image: %s\n", e.what());
      return false;
    } catch (const VulkanError& e) {  // a pipeline the driver refused: the old ones are still there
      fprintf(stderr, "watch: pipeline error, keeping the last good image: %s\n", e.what());
      return false;
    }
  }

  bool reloadScene() {
    try {
      Scene next = loadGltf(s_.scenePath.string(), s_.load);
      vkDeviceWaitIdle(s_.ctx->device);
      destroyGpuScene(*s_.ctx, *gpuScene_);
      gpuScene_.reset();
      scene_ = std::move(next);
      gpuScene_ = uploadScene(*s_.ctx, scene_);
      return true;
    } catch (const SceneError& e) {
      fprintf(stderr, "watch: scene error, keeping the last good scene: %s\n", e.what());
      return false;
    }
  }

  bool isSceneFile(const fs::path& file) const { return fs::weakly_canonical(file) == sceneFile_; }
  bool isRelevant(const fs::path& file) const { return isShaderFile(file) || isSceneFile(file); }

  // One line per render: what changed, the compile, pipeline creation and render times.
  void render(const std::string& what, std::chrono::steady_clock::time_point changeSeen) {
    abandoned_ = false;
    PassRunner::setInterruptCheck([this] {
      if (stopRequested) throw RenderAbandoned{};
      for (const fs::path& file : files_.poll())
        if (isRelevant(file)) throw RenderAbandoned{};
    });
    try {
      MethodRun run = runMethod(s_.settings, *s_.ctx, *s_.pipelines, *gpuScene_, s_.callbacks);
      PassRunner::setInterruptCheck({});
      s_.writeOutputs(scene_, *gpuScene_, run);
      double pipelineMs = 0;
      const auto& records = s_.pipelines->compileRecords();
      for (size_t i = recordsMark_; i < records.size(); ++i) pipelineMs += records[i].compileMs;
      // The first render compiles its passes as it goes: their glslang time is inside its render time.
      std::string compile = what == kFirstRender ? "" : "compile " + std::to_string(int(compileMs_ + 0.5)) + " ms, ";
      printf("watch: %s: %spipelines %.0f ms, render %.0f ms, %.0f ms from the change to the image\n", what.c_str(),
             compile.c_str(), pipelineMs, run.output.wallMs, millisecondsSince(changeSeen));
      fflush(stdout);
    } catch (const RenderAbandoned&) {
      PassRunner::setInterruptCheck({});
      vkDeviceWaitIdle(s_.ctx->device);
      abandoned_ = true;
      if (!stopRequested) printf("watch: a file changed during the render: abandoned\n");
      fflush(stdout);
    } catch (const ShaderError& e) {  // compiled, but the host and the shader disagree
      PassRunner::setInterruptCheck({});
      vkDeviceWaitIdle(s_.ctx->device);
      fprintf(stderr, "watch: shader error, keeping the last good image: %s\n", e.what());
      s_.pipelines->restorePreviousPasses();
    }
    compileMs_ = 0;
  }

  WatchSession& s_;
  Scene scene_;
  std::optional<GpuScene> gpuScene_;
  ShaderIncludeGraph graph_;
  const fs::path sceneFile_;
  FileWatcher files_;
  std::set<std::string> pendingPasses_;  // changed, not yet compiled (an error waits for the fix)
  bool abandoned_ = false;               // the last render was abandoned: its image is still to come
  double compileMs_ = 0;
  size_t recordsMark_ = 0;  // compileRecords() before this reload: the pipelines built since are its own
};

}  // namespace

int watchLoop(WatchSession& session, Scene scene) {
  stopRequested = false;
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  {
    Watcher watcher(session, std::move(scene));
    printf("watch: watching %s and %s (Ctrl-C ends)\n", session.shaderFolder.c_str(), session.scenePath.c_str());
    fflush(stdout);
    watcher.run();
  }
  printf("watch: stopped\n");
  return 0;
}

}  // namespace manylight
