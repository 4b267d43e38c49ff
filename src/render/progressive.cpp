#include "render/progressive.h"
#include "gpu/stopwatch.h"

#include <chrono>
#include <cmath>

#include "render/image_compare.h"

namespace manylight {
namespace {

// The mean of the iterations summed into `halves` (even and odd).
Image meanOfHalves(const Image (&halves)[2], uint32_t iterations) {
  Image mean = blackImage(halves[0].width, halves[0].height);
  for (const Image& half : halves) addScaled(mean, half, 1.0 / iterations);
  return mean;
}

// The passes of every iteration, summed by name, in the order of first use.
void addPasses(std::vector<PassTiming>& total, const std::vector<PassTiming>& passes) {
  for (const PassTiming& p : passes) {
    auto it = std::find_if(total.begin(), total.end(), [&](const PassTiming& t) { return t.name == p.name; });
    if (it == total.end()) {
      total.push_back(p);
      continue;
    }
    it->gpuMs += p.gpuMs;
    it->submissions += p.submissions;
    it->pieces += p.pieces;
    it->countedFlops += p.countedFlops;
  }
}

// Iteration i's options: its seeds (the pixels' and, for row-column sampling, the choices').
ParsedOptions iterationOptions(const ParsedOptions& options, uint32_t i) {
  ParsedOptions it = options;
  it.set("--seed", std::to_string(iterationSeed(options.integer("--seed", 0, UINT32_MAX), i)));
  it.set("--choice-seed", std::to_string(iterationSeed(options.integer("--choice-seed", 0, UINT32_MAX), i)));
  it.set("--iteration-index", std::to_string(i));
  it.set("--pixel-seed", options.text("--seed"));
  return it;
}

}  // namespace

ProgressiveBudget progressiveBudget(const ParsedOptions& options) {
  ProgressiveBudget budget;
  budget.iterations = options.has("--iterations") ? options.integer("--iterations", 1, 1u << 20) : 1;
  budget.seconds = options.has("--time") ? options.number("--time", 1e-3, 1e7) : 0;
  budget.targetRelMse = options.has("--target-error") ? options.number("--target-error", 1e-12, 1e6) : 0;
  // A budget of time or error alone runs as many iterations as it takes.
  if (!options.has("--iterations") && (budget.seconds > 0 || budget.targetRelMse > 0)) budget.iterations = 1u << 20;
  return budget;
}

uint32_t iterationSeed(uint32_t seed, uint32_t iteration) { return seed + iteration * 0x9e3779b9u; }

std::optional<gpu::PixelSamples> iterationPixelSamples(const ParsedOptions& options, uint32_t samplesPerRender) {
  if (!options.has("--pixel-seed")) return std::nullopt;
  const uint32_t seed = options.integer("--pixel-seed", 0, UINT32_MAX);
  const uint32_t iteration = options.integer("--iteration-index", 0, UINT32_MAX);
  return gpu::PixelSamples{seed, iteration * samplesPerRender};  // wraps after 2^32 samples, as the sequence does
}

double estimatedRelMse(const Image& evenSum, uint32_t nEven, const Image& oddSum, uint32_t nOdd, bool guardRareSamples) {
  if (nEven == 0 || nOdd == 0) return INFINITY;
  const double n = double(nEven) + nOdd, weight = double(nEven) * nOdd / (n * n);
  double sum = 0;
  size_t terms = 0;
  for (size_t i = 0; i < evenSum.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double a = evenSum.pixels[i][c] / nEven, b = oddSum.pixels[i][c] / nOdd;
      const double mean = (evenSum.pixels[i][c] + oddSum.pixels[i][c]) / n;
      const double lesser = std::max(0.0, std::min(a, b));
      const double scale = guardRareSamples ? std::min(mean, 2 * lesser) : mean;  // the header says why
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      // E[(a - b)^2] = var(one iteration) (1/nEven + 1/nOdd); the mean's variance is var / n.
      sum += (a - b) * (a - b) * weight / (scale * scale + kRelMseEpsilon);
      terms++;
    }
  return terms ? sum / terms : 0.0;
}

MethodRun runIterations(const MethodEntry& entry, const ParsedOptions& options, VulkanContext& ctx,
                        PipelineLibrary& pipelines, GpuScene& scene, uint32_t width, uint32_t height,
                        const ProgressFn& progress, const IterationObserver& observe) {
  const ProgressiveBudget budget = progressiveBudget(options);
  if (!budget.progressive()) return entry.run(options, ctx, pipelines, scene, width, height, progress);
  const auto start = std::chrono::steady_clock::now();
  auto elapsedSeconds = [&] { return millisecondsSince(start) / 1000; };
  MethodRun total;
  Image halves[2];
  uint32_t counts[2] = {0, 0};
  std::map<std::string, Image> layerSums;
  double estimate = INFINITY;
  std::string stopped = "iterations";
  uint32_t n = 0;
  while (n < budget.iterations) {
    MethodRun run = entry.run(iterationOptions(options, n), ctx, pipelines, scene, width, height, {});
    if (n == 0) {
      halves[0] = halves[1] = blackImage(run.output.image.width, run.output.image.height);
      total = run;
      total.output.passes.clear();
      total.output.samplesPerPixel = total.output.nonFiniteSamples = total.output.negativeSamples = 0;
      total.output.raysTraced = 0;
      for (const auto& [name, layer] : run.output.layers) layerSums[name] = blackImage(layer.width, layer.height);
    }
    addScaled(halves[n % 2], run.output.image);
    counts[n % 2]++;
    for (const auto& [name, layer] : run.output.layers) addScaled(layerSums[name], layer);
    addPasses(total.output.passes, run.output.passes);
    total.output.samplesPerPixel += run.output.samplesPerPixel;
    total.output.nonFiniteSamples += run.output.nonFiniteSamples;
    total.output.negativeSamples += run.output.negativeSamples;
    total.output.raysTraced += run.output.raysTraced;
    total.output.methodStats = run.output.methodStats;  // the last iteration's
    ++n;
    estimate = estimatedRelMse(halves[0], counts[0], halves[1], counts[1]);
    if (observe) observe(meanOfHalves(halves, n), elapsedSeconds(), n);
    if (progress) progress(budget.seconds > 0 ? std::min(1.0, elapsedSeconds() / budget.seconds) : double(n) / budget.iterations);
    if (budget.seconds > 0 && elapsedSeconds() >= budget.seconds) {
      stopped = "time";
      break;
    }
    if (budget.targetRelMse > 0 && n >= kMinEstimateIterations && estimate <= budget.targetRelMse) {
      stopped = "target error";
      break;
    }
  }
  total.output.image = meanOfHalves(halves, n);
  for (auto& [name, sum] : layerSums) {
    total.output.layers[name] = blackImage(sum.width, sum.height);
    addScaled(total.output.layers[name], sum, 1.0 / n);
  }
  total.output.wallMs = elapsedSeconds() * 1000;
  total.output.methodStats["progressive"] = {
      {"iterations", n},
      {"stopped_by", stopped},
      {"estimated_rel_mse", std::isfinite(estimate) ? nlohmann::json(estimate) : nlohmann::json(nullptr)},
      {"budget_seconds", budget.seconds},
      {"target_rel_mse", budget.targetRelMse}};
  total.settings["seed"] = options.integer("--seed", 0, UINT32_MAX);
  total.settings["iterations"] = n;
  return total;
}

}  // namespace manylight
