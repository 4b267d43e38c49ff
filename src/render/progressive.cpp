#include "render/progressive.h"

#include <chrono>
#include <cmath>

#include "gpu/stopwatch.h"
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

nlohmann::json finiteOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

ProgressiveBudget progressiveBudget(const ProgressiveSettings& settings) {
  ProgressiveBudget budget;
  budget.seconds = settings.seconds.value_or(0);
  budget.targetRelMse = settings.targetRelMse.value_or(0);
  const bool openEnded = budget.seconds > 0 || budget.targetRelMse > 0;
  budget.iterations = settings.iterations.value_or(openEnded ? 1u << 20 : 1u);
  budget.minimumIterations = std::min(settings.minimumIterations, budget.iterations);
  return budget;
}

uint32_t iterationSeed(uint32_t seed, uint32_t iteration) { return seed + iteration * 0x9e3779b9u; }

std::optional<gpu::PixelSamples> iterationPixelSamples(const std::optional<ProgressiveIteration>& iteration,
                                                       uint32_t samplesPerRender) {
  if (!iteration) return std::nullopt;
  // Wraps after 2^32 samples, as the sequence does.
  return gpu::PixelSamples{iteration->pixelSeed, iteration->index * samplesPerRender};
}

RelMseEstimate estimateRelMseOfHalves(const Image& evenSum, uint32_t nEven, const Image& oddSum, uint32_t nOdd) {
  if (nEven == 0 || nOdd == 0) return {};
  const double n = double(nEven) + nOdd, weight = double(nEven) * nOdd / (n * n);
  double sum = 0, sumOfSquares = 0;
  size_t terms = 0, pixels = 0;
  for (size_t i = 0; i < evenSum.pixels.size(); ++i) {
    double pixelSum = 0;
    int pixelTerms = 0;
    for (int c = 0; c < 3; ++c) {
      const double a = evenSum.pixels[i][c] / nEven, b = oddSum.pixels[i][c] / nOdd;
      const double mean = (evenSum.pixels[i][c] + oddSum.pixels[i][c]) / n;
      const double lesser = std::max(0.0, std::min(a, b));
      const double scale = std::min(mean, 2 * lesser);  // the header says why
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      // E[(a - b)^2] = var(one iteration) (1/nEven + 1/nOdd); the mean's variance is var / n.
      pixelSum += (a - b) * (a - b) * weight / (scale * scale + kRelMseEpsilon);
      pixelTerms++;
    }
    if (!pixelTerms) continue;
    sum += pixelSum;
    terms += pixelTerms;
    const double pixelTerm = pixelSum / pixelTerms;
    sumOfSquares += pixelTerm * pixelTerm;
    pixels++;
  }
  if (!terms) return {0.0, 0.0};
  RelMseEstimate estimate;
  estimate.value = sum / terms;
  // The pixels' terms spread about the estimate (a pixel with a non-finite channel weighs a little more).
  const double spread = std::max(0.0, sumOfSquares / pixels - estimate.value * estimate.value);
  estimate.standardError = pixels > 1 ? std::sqrt(spread / (pixels - 1)) : INFINITY;
  return estimate;
}

double estimatedRelMse(const Image& evenSum, uint32_t nEven, const Image& oddSum, uint32_t nOdd) {
  return estimateRelMseOfHalves(evenSum, nEven, oddSum, nOdd).value;
}

IterationsRun renderIterations(const ProgressiveBudget& budget, const IterationRender& render, const ProgressFn& progress,
                               const IterationObserver& observe) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsedSeconds = [&] { return millisecondsSince(start) / 1000; };
  RenderOutput total;
  Image halves[2];
  uint32_t counts[2] = {0, 0};
  std::map<std::string, Image> layerSums;
  RelMseEstimate estimate;
  std::string stopped = "iterations";
  uint32_t n = 0;
  while (n < budget.iterations) {
    RenderOutput run = render(n);
    if (n == 0) {
      halves[0] = halves[1] = blackImage(run.image.width, run.image.height);
      for (const auto& [name, layer] : run.layers) layerSums[name] = blackImage(layer.width, layer.height);
      total.counters = run.counters;
    }
    addScaled(halves[n % 2], run.image);
    counts[n % 2]++;
    for (const auto& [name, layer] : run.layers) addScaled(layerSums[name], layer);
    addPasses(total.passes, run.passes);
    total.samplesPerPixel += run.samplesPerPixel;
    total.nonFiniteSamples += run.nonFiniteSamples;
    total.negativeSamples += run.negativeSamples;
    total.raysTraced += run.raysTraced;
    total.methodStats = run.methodStats;  // the last iteration's
    ++n;
    estimate = estimateRelMseOfHalves(halves[0], counts[0], halves[1], counts[1]);
    // One reading of the clock per iteration: the time an observer is told is the time the budget is checked
    // against, so the iteration that stops the run is seen at or past the budget.
    const double seconds = elapsedSeconds();
    if (observe) observe(meanOfHalves(halves, n), seconds, n);
    if (progress)
      progress(budget.seconds > 0 ? std::min(1.0, seconds / budget.seconds) : double(n) / budget.iterations,
               "iteration " + std::to_string(n));
    if (budget.seconds > 0 && seconds >= budget.seconds && n >= budget.minimumIterations) {
      stopped = "time";
      break;
    }
    if (budget.targetRelMse > 0 && n >= kMinEstimateIterations &&
        estimate.value + kTargetStandardErrors * estimate.standardError <= budget.targetRelMse) {
      stopped = "target error";
      break;
    }
  }
  if (progress) progress(1.0, stopped);
  total.image = meanOfHalves(halves, n);
  for (auto& [name, sum] : layerSums) {
    total.layers[name] = blackImage(sum.width, sum.height);
    addScaled(total.layers[name], sum, 1.0 / n);
  }
  total.wallMs = elapsedSeconds() * 1000;
  total.methodStats["progressive"] = {
      {"iterations", n},
      {"stopped_by", stopped},
      {"estimated_rel_mse", finiteOrNull(estimate.value)},
      {"estimated_rel_mse_standard_error", finiteOrNull(estimate.standardError)},
      {"budget_seconds", budget.seconds},
      {"target_rel_mse", budget.targetRelMse}};
  return {std::move(total), n};
}

}  // namespace manylight
