// Progressive rendering: a method's render repeated as iterations, each with its own seed (new primary
// samples and, for the many-light methods, a new light set and clustering), accumulated into their mean,
// until an iteration count, a wall-time budget or an estimated error is reached. The mean of unbiased
// iterations (the path tracer, compensated VPLs) is unbiased; that of clamped or spherical lights
// converges to their biased limit, which no iteration count removes.
//
// The error estimate comes from the render itself: the iterations are split into two halves (even and
// odd), whose difference estimates the variance of their mean per pixel and channel, relative as
// `compare` measures relMSE (epsilon 1e-2). It is the relMSE against the method's own limit: the true
// error for unbiased methods, and for biased ones their noise only.
#pragma once
#include <functional>
#include <optional>

#include "render/frame_settings.h"
#include "render/image.h"
#include "render/render_output.h"
#include "shaders/lib/render_types.h"

namespace manylight {

struct ProgressiveBudget {
  uint32_t iterations = 1;      // at most (the default, 1, is a plain render)
  double seconds = 0;           // > 0: stop after the iteration that crosses this much wall time
  double targetRelMse = 0;      // > 0: stop once the estimate is below it by kTargetStandardErrors (after kMinEstimateIterations)
  uint32_t minimumIterations = 1;  // the time budget stops no run before these
  bool progressive() const { return iterations > 1 || seconds > 0 || targetRelMse > 0; }
};

// An estimate from two halves of 2 iterations each is too noisy to stop on.
constexpr uint32_t kMinEstimateIterations = 4;

// A budget of time or error alone runs as many iterations as it takes.
ProgressiveBudget progressiveBudget(const ProgressiveSettings& settings);

// The seed of iteration i: the render's own for i = 0, so one iteration is the plain render.
uint32_t iterationSeed(uint32_t seed, uint32_t iteration);

// The pixel samples of a progressive iteration of `samplesPerRender` per pixel: iteration I takes the
// points after the I x samplesPerRender of the iterations before it, rotated by the run's seed, so the
// run's pixel samples are stratified as one render's would be. None for a plain render (its own seed's).
std::optional<gpu::PixelSamples> iterationPixelSamples(const std::optional<ProgressiveIteration>& iteration,
                                                       uint32_t samplesPerRender);

// The relMSE of the mean of `even` and `odd` halves' iterations (their sums over nEven and nOdd
// iterations), estimated from their difference. Each pixel channel's squared difference is divided by
// the square of the mean (+ epsilon), or of twice the lesser half's mean where that is less: a rare
// sample of a heavy tail (a caustic path worth thousands in a pixel worth 0.4) lands in one half and
// inflates the mean with it, so the mean alone would hide the very error it caused (docs/methods/pt.md,
// "references you can trust"). Halves that agree within a factor of 3 keep the mean.
double estimatedRelMse(const Image& evenSum, uint32_t nEven, const Image& oddSum, uint32_t nOdd);

// That estimate with its standard error: the spread of the pixels' terms (each pixel's three channels one
// term) over the square root of their count, as for independent pixels. The path tracer's pixels are:
// each samples its own paths. A light set shared by every pixel makes them correlated, and the figure
// then says less than the estimate's true spread.
struct RelMseEstimate {
  double value = INFINITY;
  double standardError = INFINITY;
};
RelMseEstimate estimateRelMseOfHalves(const Image& evenSum, uint32_t nEven, const Image& oddSum, uint32_t nOdd);

// A target error stops the run once the estimate lies this many of its standard errors below it: the
// run stops the first time a noisy estimate crosses the target, so stopping on the estimate alone would
// stop where it happens to read low. Small images need it: the kitchen's path tracer at 256x192 has a
// standard error of 0.7 % of its estimate, at 64x48 3 %.
constexpr double kTargetStandardErrors = 2;

// Called after every iteration with the mean so far, the wall seconds since the first began and the
// iterations in it (the sweep's progressive curves).
using IterationObserver = std::function<void(const Image& mean, double seconds, uint32_t iterations)>;
// Renders iteration i (its seeds and state are the caller's to set).
using IterationRender = std::function<RenderOutput(uint32_t iteration)>;

struct IterationsRun {
  RenderOutput output;  // the mean image and layers, passes and counts summed, the last iteration's stats
  uint32_t iterations = 0;
};

// Runs iterations under the budget, at least one. output.methodStats["progressive"] says how many ran,
// what stopped them and the estimated relMSE.
IterationsRun renderIterations(const ProgressiveBudget& budget, const IterationRender& render,
                               const ProgressFn& progress = {}, const IterationObserver& observe = {});

}  // namespace manylight
