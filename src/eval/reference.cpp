#include "eval/reference.h"
#include "gpu/stopwatch.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "render/methods/run_method.h"
#include "render/progressive.h"

namespace manylight {
namespace {

struct Trial {
  RenderSettings settings;
  std::string args;  // the settings as a command line
  MethodRun run;
  uint32_t iterations = 0;
  double seconds = 0, estimate = INFINITY;
  double cost() const { return estimate * seconds; }  // relMSE x time: lower converges faster
};

// The two unbiased candidates: the path tracer, and compensated VPLs seen through shadow rays.
std::vector<RenderSettings> candidates(const GpuScene& scene) {
  RenderSettings pt = presetSettings(Method::PathTracer);
  pt.frame.samplesPerPixel = 16;
  std::vector<RenderSettings> all = {pt};
  // (16 direct-light pixel samples of one light sample each did not lower the compensated candidate's
  // error: the corner light's error is compensation's rare paths onto the hot corner, not its glints.)
  if (scene.features.lights() > 0) {
    RenderSettings vpl = presetSettings(Method::Vpl);
    vpl.manyLight.compensation.enabled = true;
    vpl.manyLight.lights.count = 256;
    vpl.manyLight.visibility.mode = VplVisibility::Ray;
    all.push_back(vpl);
  }
  return all;
}

// Iterations of `candidate`: exactly `iterations`, or where that is 0 as many as `seconds` take (at least
// kMinEstimateIterations).
Trial runCandidate(const RenderSettings& candidate, VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                   uint32_t width, uint32_t height, double seconds, uint32_t iterations, uint32_t seed,
                   const ProgressFn& progress) {
  Trial trial;
  trial.settings = candidate;
  trial.args = formatRenderArguments(candidate);
  RenderSettings budgeted = candidate;
  budgeted.frame.width = width;
  budgeted.frame.height = height;
  budgeted.frame.seed = seed;
  if (iterations > 0) {
    budgeted.progressive.iterations = iterations;
  } else {
    budgeted.progressive.seconds = seconds;
    budgeted.progressive.iterations = 1u << 20;
    budgeted.progressive.minimumIterations = kMinEstimateIterations;
  }
  MethodCallbacks callbacks;
  callbacks.progress = progress;
  trial.run = runMethod(budgeted, ctx, pipelines, scene, callbacks);
  const nlohmann::json& p = trial.run.output.methodStats["progressive"];
  trial.iterations = p["iterations"];
  trial.seconds = trial.run.output.wallMs / 1000;
  if (p["estimated_rel_mse"].is_number()) trial.estimate = p["estimated_rel_mse"];
  return trial;
}

}  // namespace

ReferenceRender renderReference(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t width,
                                uint32_t height, const ReferenceBudget& budget, uint32_t seed,
                                const std::function<void(const std::string&)>& log, const ProgressFn& progress) {
  // The trials take a tenth of the budget each, the rest the remainder: progress over the whole.
  auto span = [&](double from, double to, const std::string& what) -> ProgressFn {
    if (!progress) return {};
    return [=](double f, const std::string& stage) { progress(from + (to - from) * f, what + ", " + stage); };
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<Trial> trials;
  const std::vector<RenderSettings> tried = candidates(scene);
  for (const RenderSettings& candidate : tried) {
    const double from = 0.1 * double(trials.size());
    if (log) log("trying " + formatRenderArguments(candidate));
    const uint32_t trialIterations = budget.iterations ? std::max(kMinEstimateIterations, *budget.iterations / 10) : 0;
    trials.push_back(runCandidate(candidate, ctx, pipelines, scene, width, height, 0.1 * budget.seconds, trialIterations, seed,
                                  span(from, from + 0.1, "trying " + std::string(methodName(candidate.method)))));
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
  const bool moreIterations = budget.iterations ? *budget.iterations > best.iterations : budget.seconds > spent;
  if (moreIterations) {
    if (log) log("rendering " + best.args + (budget.iterations ? " for the remaining iterations" : " for the remaining time"));
    // Its seeds follow the trial's (iterationSeed is linear in the iteration), so no iteration repeats one.
    const uint32_t remaining = budget.iterations ? *budget.iterations - best.iterations : 0;
    Trial more = runCandidate(best.settings, ctx, pipelines, scene, width, height, budget.seconds - spent, remaining,
                              iterationSeed(seed, best.iterations),
                              span(0.1 * double(tried.size()), 1.0, std::string(methodName(best.settings.method))));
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
