#include "render/methods.h"

#include <algorithm>
#include <sstream>

#include "render/progressive.h"

namespace manylight {

const std::vector<const MethodEntry*>& methodRegistry() {
  static const std::vector<const MethodEntry*> methods = {&automaticMethod(), &pathTracerMethod(), &instantRadiosityMethod(),
                                                          &sphericalLightsMethod(), &rowColumnMethod()};
  return methods;
}

std::vector<std::string> methodNames() {
  std::vector<std::string> names;
  for (const MethodEntry* m : methodRegistry()) names.push_back(m->name);
  return names;
}

const MethodEntry& findMethod(const std::string& name) {
  std::string names;
  for (const MethodEntry* m : methodRegistry()) {
    if (m->name == name) return *m;
    names += (names.empty() ? "" : ", ") + m->name;
  }
  throw UsageError("--method: unknown method '" + name + "' (choose from: " + names + ")");
}

// The options every method reads (each with its own range and default where it has one).
const std::vector<OptionSpec>& sharedOptions() {
  static const std::vector<OptionSpec> options = [] {
    std::string methods;
    for (const MethodEntry* m : methodRegistry()) methods += (methods.empty() ? "" : ", ") + m->name + " (" + m->summary + ")";
    return std::vector<OptionSpec>{
        {"--method", "NAME", methodRegistry().front()->name, methods},
        {"--spp", "N", "", "samples per pixel (default: 64 for pt; primary hits per pixel, 1, for vpl)"},
        {"--width", "W", "512", "image width in pixels"},
        {"--height", "H", "512", "image height in pixels"},
        {"--seed", "S", "1", "seed of the per-pixel random sequences"},
        {"--iterations", "N", "1", "progressive: renders of their own seeds, averaged (see --time, --target-error)"},
        {"--time", "SECONDS", "", "progressive: stop after the iteration that crosses this wall time"},
        {"--iteration-index", "I", "0", "progressive (set by it): this render's iteration; --clamp progressive reads it"},
        {"--pixel-seed", "S", "", "progressive (set by it): the seed of its pixel jitter, the first iteration's --seed"},
        {"--target-error", "E", "", "progressive: stop once the relMSE estimated from two halves of the iterations is below E"},
        {"--shader-variants", "specialised|general", "specialised",
         "pipelines compiled for the scene's features only, or with every feature (textures, anisotropy, ...)"},
    };
  }();
  return options;
}

// "vpl, mrcs": the method that declares an option and those that borrow it.
std::string methodsReading(const MethodEntry& owner, const std::string& option) {
  std::string names = owner.name;
  for (const MethodEntry* m : methodRegistry())
    if (std::find(m->borrowedOptions.begin(), m->borrowedOptions.end(), option) != m->borrowedOptions.end())
      names += ", " + m->name;
  return names;
}

const std::vector<OptionSpec>& methodOptions() {
  static const std::vector<OptionSpec> options = [] {
    std::vector<OptionSpec> all = sharedOptions();
    for (const MethodEntry* m : methodRegistry())
      for (OptionSpec o : m->options) {
        o.help = methodsReading(*m, o.name) + ": " + o.help;
        all.push_back(o);
      }
    return all;
  }();
  return options;
}

ParsedOptions parseMethodArgs(const std::string& args) {
  std::vector<std::string> words{"manylight", "render"};
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  return parseOptions(methodOptions(), int(argv.size()), argv.data(), 2);
}

std::vector<std::string> validateMethodOptions(const std::string& method, const ParsedOptions& options) {
  std::vector<std::string> unused;
  std::vector<std::string> shared;
  for (const OptionSpec& o : sharedOptions()) shared.push_back(o.name);
  const MethodEntry& running = findMethod(method);
  for (const MethodEntry* m : methodRegistry()) {
    if (m->name == method) {
      m->settings(options);
      continue;
    }
    // A bad value of another method's own option is a mistake even where it does not apply; the shared
    // ones (--spp ...) are that method's business only when it runs.
    m->settings(options.without(shared));
    for (const OptionSpec& o : m->options) {
      bool borrowed = std::find(running.borrowedOptions.begin(), running.borrowedOptions.end(), o.name) !=
                      running.borrowedOptions.end();
      if (options.has(o.name) && !borrowed)
        unused.push_back(o.name + " does not apply to --method " + method + "; ignored");
    }
  }
  return unused;
}

MethodRun runMethod(const std::string& method, const ParsedOptions& options, VulkanContext& ctx,
                    PipelineLibrary& pipelines, GpuScene& scene, uint32_t width, uint32_t height,
                    const ProgressFn& progress) {
  const uint64_t submissionsBefore = ctx.submissions, waitsBefore = ctx.hostWaits;
  specialiseShaders(scene, options.choice("--shader-variants", {"specialised", "general"}) == "specialised");
  // The automatic plan runs its pilot once, then its method under the budget (runIterations there).
  const MethodEntry& entry = findMethod(method);
  MethodRun run = entry.name == "auto" ? entry.run(options, ctx, pipelines, scene, width, height, progress)
                                       : runIterations(entry, options, ctx, pipelines, scene, width, height, progress);
  run.output.submissions = ctx.submissions - submissionsBefore;
  run.output.hostWaits = ctx.hostWaits - waitsBefore;
  return run;
}

}  // namespace manylight
