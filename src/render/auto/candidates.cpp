#include "render/auto/candidates.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <tuple>
#include <stdexcept>

#include "render/image_compare.h"
#include "render/progressive.h"

namespace manylight {

double predictedVariance(const CandidateEstimate& c) { return c.varianceRelMse * c.noiseAllowance; }

uint32_t rendersInBudget(const CandidateEstimate& c, const CandidateBudget& budget) {
  if (!(c.varianceRelMse > 0)) return 1;  // a render with no noise (a black image): more would add nothing
  double fit = 1;
  if (budget.toTarget()) {
    const double left = budget.targetRelMse - c.biasRelMse;
    fit = left > 0 ? std::ceil(predictedVariance(c) / left) : kMaxRenders;
  } else if (c.renderMs > 0) {
    fit = std::floor(budget.ms / c.renderMs);
  }
  if (!(fit > 1) || !std::isfinite(fit)) return 1;
  return uint32_t(std::min(double(kMaxRenders), fit));
}

double predictedRelMse(const CandidateEstimate& c, const CandidateBudget& budget) {
  return c.biasRelMse + predictedVariance(c) / rendersInBudget(c, budget);
}

double predictedMs(const CandidateEstimate& c, const CandidateBudget& budget) {
  return c.renderMs * rendersInBudget(c, budget);
}

bool reachesTarget(const CandidateEstimate& c, const CandidateBudget& budget) {
  return budget.toTarget() && predictedRelMse(c, budget) <= budget.targetRelMse * (1 + 1e-9);
}

double oneRenderRelMse(const Image& a, const Image& b) {
  return 2 * estimatedRelMse(a, 1, b, 1);  // the relMSE of the two renders' mean is half that of one
}

namespace {

// The mean over every pixel channel of term(pixel, channel) / (scale^2 + epsilon), relative as compare's
// relMSE is; a channel where the scale or any of `images` is not finite is left out.
template <class Term>
double meanRelativeToScale(const std::vector<const Image*>& images, const Image& scale, Term term) {
  for (const Image* image : images)
    if (image->pixels.size() != scale.pixels.size()) throw std::logic_error("pilot images of different sizes");
  double sum = 0;
  size_t terms = 0;
  for (size_t i = 0; i < scale.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double s = scale.pixels[i][c];
      bool finite = std::isfinite(s);
      for (const Image* image : images) finite = finite && std::isfinite(image->pixels[i][c]);
      if (!finite) continue;
      sum += term(i, c) / (s * s + kRelMseEpsilon);
      terms++;
    }
  return terms ? sum / terms : 0.0;
}

}  // namespace

double oneRenderRelMse(const std::vector<const Image*>& renders, const Image& scale) {
  if (renders.size() < 2) throw std::logic_error("a render's noise from fewer than two renders");
  return meanRelativeToScale(renders, scale, [&](size_t i, int c) {
    double mean = 0, squares = 0;
    for (const Image* r : renders) mean += r->pixels[i][c];
    mean /= renders.size();
    for (const Image* r : renders) squares += (r->pixels[i][c] - mean) * (r->pixels[i][c] - mean);
    return squares / (renders.size() - 1);  // unbiased: of two, (a - b)^2 / 2
  });
}

Image meanImage(const Image& a, const Image& b) {
  Image mean = blackImage(a.width, a.height);
  addScaled(mean, a, 0.5);
  addScaled(mean, b, 0.5);
  return mean;
}

Image medianImage(const std::vector<const Image*>& images) {
  if (images.empty()) throw std::logic_error("the median of no image");
  Image median = blackImage(images.front()->width, images.front()->height);
  std::vector<float> values(images.size());
  for (size_t i = 0; i < median.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      for (size_t k = 0; k < images.size(); ++k) values[k] = images[k]->pixels.at(i)[c];
      std::sort(values.begin(), values.end());
      const size_t n = values.size();
      median.pixels[i][c] = n % 2 ? values[n / 2] : 0.5f * (values[n / 2 - 1] + values[n / 2]);
    }
  return median;
}

namespace {

struct ChannelSums {
  std::array<double, 3> mean{};      // of the two images' mean, per channel
  std::array<double, 3> variance{};  // of that mean
};

// The image mean of two independent renders, per channel, and its variance: the larger of what the
// pixels' differences say (independent pixels, as a path tracer's) and what the two means' difference
// says (pixels that share their noise, as all those a virtual light reaches).
ChannelSums meanOfTwo(const Image& a, const Image& b) {
  if (a.pixels.size() != b.pixels.size() || a.pixels.empty()) throw std::logic_error("pilot images of different sizes");
  ChannelSums s;
  const double n = double(a.pixels.size());
  for (int c = 0; c < 3; ++c) {
    double sumA = 0, sumB = 0, pixelVariance = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
      const double x = a.pixels[i][c], y = b.pixels[i][c];
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      sumA += x;
      sumB += y;
      pixelVariance += (x - y) * (x - y) / 4;  // var((x + y) / 2) = var(x) / 2, var(x) ~ (x - y)^2 / 2
    }
    s.mean[c] = (sumA + sumB) / (2 * n);
    const double meansDiffer = (sumA - sumB) * (sumA - sumB) / (4 * n * n);
    s.variance[c] = std::max(pixelVariance / (n * n), meansDiffer);
  }
  return s;
}

// What a relative bias b of every pixel adds to the relMSE: b^2 v^2 / (v^2 + epsilon), averaged.
std::array<double, 3> relMsePerSquaredBias(const Image& reference) {
  std::array<double, 3> weight{};
  for (int c = 0; c < 3; ++c) {
    double sum = 0;
    for (const glm::vec4& p : reference.pixels) {
      const double v = std::isfinite(p[c]) ? p[c] : 0.0;
      sum += v * v / (v * v + kRelMseEpsilon);
    }
    weight[c] = reference.pixels.empty() ? 0 : sum / reference.pixels.size();
  }
  return weight;
}

}  // namespace

double relativeMeanError(const Image& a, const Image& b) {
  const ChannelSums s = meanOfTwo(a, b);
  double error = 0;
  for (int c = 0; c < 3; ++c)
    if (s.mean[c] > 0) error += std::sqrt(s.variance[c]) / s.mean[c];
  return error;
}

namespace {

double channelSum(const Image& image, int channel) {
  double sum = 0;
  for (const glm::vec4& p : image.pixels)
    if (std::isfinite(p[channel])) sum += p[channel];
  return sum;
}

// The relMSE that mean ratios off 1 by more than their standard errors explain (0 for an unbiased one).
void addBiasOfRatios(CandidateEstimate& c, const Image& unbiasedMean) {
  const std::array<double, 3> weight = relMsePerSquaredBias(unbiasedMean);
  c.biasRelMse = 0;
  if (c.unbiased) return;
  for (int ch = 0; ch < 3; ++ch) {
    const double off = c.meanRatio[ch] - 1, error = c.meanRatioError[ch];
    c.biasRelMse += std::max(0.0, off * off - error * error) * weight[ch] / 3;
  }
}

}  // namespace

void estimateBias(CandidateEstimate& c, const Image& a, const Image& b, const Image& unbiasedA, const Image& unbiasedB) {
  const ChannelSums candidate = meanOfTwo(a, b), unbiased = meanOfTwo(unbiasedA, unbiasedB);
  for (int ch = 0; ch < 3; ++ch) {
    const double m = candidate.mean[ch], u = unbiased.mean[ch];
    if (!(u > 0)) {  // a black channel: no ratio, and nothing to lose
      c.meanRatio[ch] = 1;
      c.meanRatioError[ch] = 0;
      continue;
    }
    const double ratio = m / u;
    const double relativeVariance = candidate.variance[ch] / std::max(m * m, 1e-30) + unbiased.variance[ch] / (u * u);
    c.meanRatio[ch] = ratio;
    c.meanRatioError[ch] = std::abs(ratio) * std::sqrt(relativeVariance);
  }
  addBiasOfRatios(c, meanImage(unbiasedA, unbiasedB));
}

namespace {

// Per pixel and channel, the square of the two estimators' mean difference less what the two pairs'
// disagreement says of its noise, relative to scale: an unbiased estimate of the candidate's squared bias,
// summed over the image (not clamped per pixel, which would count noise as bias).
double pixelBiasRelMse(const Image& a, const Image& b, const Image& unbiasedA, const Image& unbiasedB, const Image& scale) {
  const double mean = meanRelativeToScale({&a, &b, &unbiasedA, &unbiasedB}, scale, [&](size_t i, int ch) {
    const double d0 = double(a.pixels[i][ch]) - unbiasedA.pixels[i][ch];
    const double d1 = double(b.pixels[i][ch]) - unbiasedB.pixels[i][ch];
    const double difference = (d0 + d1) / 2, noise = (d0 - d1) * (d0 - d1) / 4;  // var(mean) = var(d) / 2
    return difference * difference - noise;
  });
  return std::max(0.0, mean);
}

}  // namespace

void estimatePairedBias(CandidateEstimate& c, const Image& a, const Image& b, const Image& unbiasedA,
                        const Image& unbiasedB, const Image& scale) {
  for (int ch = 0; ch < 3; ++ch) {
    const double a0 = channelSum(a, ch), a1 = channelSum(b, ch), u0 = channelSum(unbiasedA, ch),
                 u1 = channelSum(unbiasedB, ch);
    if (!(u0 > 0) || !(u1 > 0)) {  // a black channel: no ratio, and nothing to lose
      c.meanRatio[ch] = 1;
      c.meanRatioError[ch] = 0;
      continue;
    }
    c.meanRatio[ch] = (a0 + a1) / (u0 + u1);
    c.meanRatioError[ch] = std::abs(a0 / u0 - a1 / u1) / 2;  // the standard error of the mean of two ratios
  }
  addBiasOfRatios(c, meanImage(unbiasedA, unbiasedB));
  if (!c.unbiased) c.biasRelMse = std::max(c.biasRelMse, pixelBiasRelMse(a, b, unbiasedA, unbiasedB, scale));
}

bool meanWithinBound(const CandidateEstimate& c) {
  if (c.unbiased) return true;
  for (int ch = 0; ch < 3; ++ch) {
    const double off = std::abs(c.meanRatio[ch] - 1) + kMeanBiasStandardErrors * c.meanRatioError[ch];
    if (!(off <= kMeanBiasBound)) return false;
  }
  return true;
}

namespace {

// Out of the bound while another candidate is within it (where none is, all compete).
bool leftOutForItsMean(const std::vector<CandidateEstimate>& candidates, const CandidateEstimate& c) {
  return !meanWithinBound(c) && std::any_of(candidates.begin(), candidates.end(), meanWithinBound);
}

}  // namespace

size_t chooseCandidate(const std::vector<CandidateEstimate>& candidates, const CandidateBudget& budget) {
  if (candidates.empty()) throw std::logic_error("no candidate to choose from");
  // Lexicographic: reaching the target (where there is one) first, then the least error or, among those
  // that reach it, the least time, then the least time.
  auto key = [&](const CandidateEstimate& c) {
    const bool reaches = reachesTarget(c, budget);
    const double error = predictedRelMse(c, budget), ms = predictedMs(c, budget);
    return std::make_tuple(budget.toTarget() && !reaches, reaches ? ms : error, ms);
  };
  std::optional<size_t> best;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (leftOutForItsMean(candidates, candidates[i])) continue;
    if (!best || key(candidates[i]) < key(candidates[*best])) best = i;
  }
  return *best;
}

std::string describeCandidates(const std::vector<CandidateEstimate>& candidates, const CandidateBudget& budget,
                               size_t chosen) {
  std::string out;
  char line[512];
  int width = 0;
  for (const CandidateEstimate& c : candidates) width = std::max(width, int(c.name.size()));
  for (size_t i = 0; i < candidates.size(); ++i) {
    const CandidateEstimate& c = candidates[i];
    const double error = predictedRelMse(c, budget);
    const uint32_t renders = rendersInBudget(c, budget);
    char renderCount[48] = "";
    if (renders > 1) snprintf(renderCount, sizeof renderCount, ", %u renders averaged", renders);
    char mean[160] = "the means' reference";
    if (!c.meanRatioOf.empty())
      snprintf(mean, sizeof mean, "mean %.3f / %.3f / %.3f (+-%.3f) of %s", c.meanRatio[0], c.meanRatio[1],
               c.meanRatio[2], std::max({c.meanRatioError[0], c.meanRatioError[1], c.meanRatioError[2]}),
               c.meanRatioOf.c_str());
    char outOfBound[96] = "";
    if (leftOutForItsMean(candidates, c))
      snprintf(outOfBound, sizeof outOfBound, "; left out: not within %.0f %% by %.0f standard errors",
               100 * kMeanBiasBound, kMeanBiasStandardErrors);
    else if (budget.toTarget() && !reachesTarget(c, budget))
      snprintf(outOfBound, sizeof outOfBound, "; does not reach relMSE %.3g", budget.targetRelMse);
    char allowance[64] = "";
    if (c.noiseAllowance != 1) snprintf(allowance, sizeof allowance, ", its pilot's noise x%g", c.noiseAllowance);
    snprintf(line, sizeof line, "  %s %-*s  predicted relMSE %.3g (bias %.0f %% of it%s), %.1f s%s; %s%s\n",
             i == chosen ? "*" : " ", width, c.name.c_str(), error, error > 0 ? 100 * c.biasRelMse / error : 0.0,
             allowance, predictedMs(c, budget) / 1000, renderCount, mean, outOfBound);
    out += line;
  }
  return out;
}

}  // namespace manylight
