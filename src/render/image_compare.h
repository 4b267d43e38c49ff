// Error metrics between two images: what `manylight compare`, the sweep and the tests report.
#pragma once
#include <array>
#include <string>

#include "render/image.h"

namespace manylight {

// relMSE = mean over pixels and channels of (a - b)^2 / (b^2 + epsilon): the error relative to the
// reference b, with epsilon keeping dark pixels from dominating.
constexpr double kRelMseEpsilon = 1e-2;

struct ImageDifference {
  double rmse = 0;
  double relMse = 0;
  std::array<double, 3> meanRatio{};  // mean(a) / mean(b) per channel (1 = same energy); NaN for a black b
  double maxAbsDifference = 0;
  size_t maxAbsDifferencePixel = 0;
  size_t nonFinitePixels = 0;  // pixels of either image that are not finite (excluded from the metrics)
};

// Throws std::runtime_error when the sizes differ.
ImageDifference compareImages(const Image& a, const Image& b);

// What independent renders of one estimator (other seeds) say of it against a reference, in relMSE's
// units (per pixel channel, relative to b^2 + epsilon): its squared bias (of their mean, less the
// mean's own noise, variance / N: an unbiased estimate, so it can come out slightly below 0 for an
// unbiased estimator) and one render's variance (the sample variance over the renders). Their sum is
// the relMSE one render is expected to have; bias / (bias + variance) is how much of it more samples
// would not remove.
struct BiasVariance {
  size_t renders = 0;
  double squaredBias = 0;
  double variance = 0;
  double expectedRelMse() const { return squaredBias + variance; }
  std::array<double, 3> meanRatio{};  // of the renders' mean image to the reference, per channel
  size_t nonFinitePixels = 0;         // pixels not finite in some image, left out
};

// Throws std::runtime_error when the sizes differ or fewer than two renders are given.
BiasVariance biasAndVariance(const std::vector<Image>& renders, const Image& reference);

// One pixel channel's term of the relative MSE: where an image's error sits. A heavy-tailed estimate
// (a reference ruled by rare samples) shows as a few terms carrying much of the whole.
struct RelMseTerm {
  size_t pixel = 0;
  int channel = 0;
  float a = 0, b = 0;
  double share = 0;  // of the sum of all terms (the relMSE times 3 x the finite pixels)
};

// The n largest terms, largest first (pixels that are not finite in either image left out, as above).
std::vector<RelMseTerm> largestRelMseTerms(const Image& a, const Image& b, size_t n);

// False-colour |a - b| (luminance-free: max over channels), black = 0, white = scale, through blue,
// green, yellow, red. scale <= 0: the largest difference.
void writeDifferenceHeatmap(const std::string& path, const Image& a, const Image& b, double scale = 0);

}  // namespace manylight
