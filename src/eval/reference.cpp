#include "eval/reference.h"
#include "gpu/stopwatch.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "render/methods.h"
#include "render/progressive.h"

namespace manylight {
namespace {

struct Trial {
  std::string args;
  MethodRun run;
  uint32_t iterations = 0;
  double seconds = 0, estimate = INFINITY;
  double cost() const { return estimate * seconds; }  // relMSE x time: lower converges faster
};

Trial runCandidate(const std::string& args, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                   uint32_t width, uint32_t height, double seconds, uint32_t seed) {
  Trial trial;
  trial.args = args;
  char budget[96];
  snprintf(budget, sizeof budget, " --time %g --seed %u --iterations %u", seconds, seed, 1u << 20);
  ParsedOptions options = parseMethodArgs(args + budget);
  trial.run = runMethod(options.text("--method"), options, ctx, pipelines, scene, width, height);
  const nlohmann::json& p = trial.run.output.methodStats["progressive"];
  trial.iterations = p["iterations"];
  trial.seconds = trial.run.output.wallMs / 1000;
  if (p["estimated_rel_mse"].is_number()) trial.estimate = p["estimated_rel_mse"];
  return trial;
}

}  // namespace

ReferenceRender renderReference(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t width,
                                uint32_t height, double seconds, uint32_t seed,
                                const std::function<void(const std::string&)>& log) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> candidates = {"--method pt --spp 16"};
  // (--direct-spp 16 --direct-samples 1 added to the compensated candidate did not lower its error: the
  // corner light's error is compensation's rare paths onto the hot corner, not its glints; README.)
  if (scene.features.lights() > 0) candidates.push_back("--method vpl --compensate --lights 256 --visibility ray");
  std::vector<Trial> trials;
  for (const std::string& args : candidates) {
    if (log) log("trying " + args);
    trials.push_back(runCandidate(args, ctx, pipelines, scene, width, height, 0.1 * seconds, seed));
  }
  ReferenceRender ref;
  for (const Trial& t : trials)
    ref.candidates.push_back({{"args", t.args}, {"iterations", t.iterations}, {"seconds", t.seconds},
                              {"estimated_rel_mse", std::isfinite(t.estimate) ? nlohmann::json(t.estimate) : nlohmann::json(nullptr)}});
  const Trial& best = *std::min_element(trials.begin(), trials.end(), [](const Trial& a, const Trial& b) {
    return a.cost() < b.cost();
  });
  ref.args = best.args;
  const double spent = millisecondsSince(start) / 1000;
  MethodRun rest;
  uint32_t restIterations = 0;
  if (seconds > spent) {
    if (log) log("rendering " + best.args + " for the remaining time");
    // Its seeds follow the trial's (iterationSeed is linear in the iteration), so no iteration repeats one.
    Trial more = runCandidate(best.args, ctx, pipelines, scene, width, height, seconds - spent,
                              iterationSeed(seed, best.iterations));
    rest = std::move(more.run);
    restIterations = more.iterations;
  }
  const uint32_t n = best.iterations + restIterations;
  // The trial's mean and the rest's, weighted by their iterations.
  ref.image = blackImage(best.run.output.image.width, best.run.output.image.height);
  addScaled(ref.image, best.run.output.image, double(best.iterations) / n);
  if (restIterations) addScaled(ref.image, rest.output.image, double(restIterations) / n);
  ref.iterations = n;
  ref.samplesPerPixel = best.run.output.samplesPerPixel + (restIterations ? rest.output.samplesPerPixel : 0);
  // The mean's variance falls as 1 / iterations: the later run's estimate, scaled to all of them.
  const double restEstimate =
      restIterations ? rest.output.methodStats["progressive"].value("estimated_rel_mse", best.estimate) : best.estimate;
  ref.estimatedRelMse = restIterations ? restEstimate * restIterations / n : best.estimate;
  ref.wallMs = millisecondsSince(start);
  return ref;
}

std::string formatEstimatedRelMse(double relMse) {
  char text[32];
  snprintf(text, sizeof text, "%.6g", relMse);
  return text;
}

std::optional<double> estimatedRelMseOf(const std::map<std::string, std::string>& header) {
  auto it = header.find(kEstimatedRelMseAttribute);
  if (it == header.end()) return std::nullopt;
  return std::atof(it->second.c_str());
}

std::string referenceWarning(const std::map<std::string, std::string>& header, double measuredRelMse) {
  const std::optional<double> own = estimatedRelMseOf(header);
  if (!own || *own <= kReferenceErrorShare * measuredRelMse) return "";
  char text[256];
  snprintf(text, sizeof text,
           "the reference's own estimated relMSE (%.3g) is not well below the error measured (%.3g): it cannot "
           "tell that error from its own noise (render a longer reference)",
           *own, measuredRelMse);
  return text;
}

}  // namespace manylight
