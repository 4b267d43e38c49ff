#include "render/image_compare.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace manylight {

namespace {

void requireSameSize(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    throw std::runtime_error("images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                             " and " + std::to_string(b.width) + "x" + std::to_string(b.height));
}

// A pixel the metrics leave out: not finite in either image.
bool leftOut(const glm::vec4& pa, const glm::vec4& pb) {
  return !std::isfinite(pa.x + pa.y + pa.z) || !std::isfinite(pb.x + pb.y + pb.z);
}

// One channel's term of the relative MSE, a against the reference b.
double relMseTerm(double a, double b) { return (a - b) * (a - b) / (b * b + kRelMseEpsilon); }

}  // namespace

ImageDifference compareImages(const Image& a, const Image& b) {
  requireSameSize(a, b);
  ImageDifference d;
  double squared = 0, relative = 0;
  std::array<double, 3> sumA{}, sumB{};
  size_t used = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec4 &pa = a.pixels[i], &pb = b.pixels[i];
    if (leftOut(pa, pb)) {
      d.nonFinitePixels++;
      continue;
    }
    used++;
    for (int c = 0; c < 3; ++c) {
      double diff = double(pa[c]) - pb[c];
      squared += diff * diff;
      relative += relMseTerm(pa[c], pb[c]);
      sumA[c] += pa[c];
      sumB[c] += pb[c];
      if (std::abs(diff) > d.maxAbsDifference) {
        d.maxAbsDifference = std::abs(diff);
        d.maxAbsDifferencePixel = i;
      }
    }
  }
  if (used) {
    d.rmse = std::sqrt(squared / (3.0 * used));
    d.relMse = relative / (3.0 * used);
  }
  for (int c = 0; c < 3; ++c) d.meanRatio[c] = sumB[c] != 0 ? sumA[c] / sumB[c] : NAN;
  return d;
}

BiasVariance biasAndVariance(const std::vector<Image>& renders, const Image& reference) {
  if (renders.size() < 2) throw std::runtime_error("bias and variance need at least two renders");
  for (const Image& r : renders) requireSameSize(r, reference);
  BiasVariance out;
  out.renders = renders.size();
  const double n = double(renders.size());
  double bias = 0, variance = 0;
  std::array<double, 3> sumMean{}, sumReference{};
  size_t used = 0;
  for (size_t i = 0; i < reference.pixels.size(); ++i) {
    const glm::vec4& pb = reference.pixels[i];
    if (std::any_of(renders.begin(), renders.end(), [&](const Image& r) { return leftOut(r.pixels[i], pb); })) {
      out.nonFinitePixels++;
      continue;
    }
    used++;
    for (int c = 0; c < 3; ++c) {
      double sum = 0, sum2 = 0;
      for (const Image& r : renders) sum += r.pixels[i][c], sum2 += double(r.pixels[i][c]) * r.pixels[i][c];
      const double mean = sum / n, s2 = std::max(0.0, (sum2 - n * mean * mean) / (n - 1));
      const double weight = 1.0 / (double(pb[c]) * pb[c] + kRelMseEpsilon);
      bias += ((mean - pb[c]) * (mean - pb[c]) - s2 / n) * weight;
      variance += s2 * weight;
      sumMean[c] += mean;
      sumReference[c] += pb[c];
    }
  }
  if (used) {
    out.squaredBias = bias / (3.0 * used);
    out.variance = variance / (3.0 * used);
  }
  for (int c = 0; c < 3; ++c) out.meanRatio[c] = sumReference[c] != 0 ? sumMean[c] / sumReference[c] : NAN;
  return out;
}

std::vector<RelMseTerm> largestRelMseTerms(const Image& a, const Image& b, size_t n) {
  requireSameSize(a, b);
  std::vector<RelMseTerm> terms;
  double total = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec4 &pa = a.pixels[i], &pb = b.pixels[i];
    if (leftOut(pa, pb)) continue;
    for (int c = 0; c < 3; ++c) {
      const double term = relMseTerm(pa[c], pb[c]);
      total += term;
      terms.push_back({i, c, pa[c], pb[c], term});
    }
  }
  n = std::min(n, terms.size());
  std::partial_sort(terms.begin(), terms.begin() + n, terms.end(),
                    [](const RelMseTerm& x, const RelMseTerm& y) { return x.share > y.share; });
  terms.resize(n);
  for (RelMseTerm& t : terms) t.share = total > 0 ? t.share / total : 0;
  return terms;
}

namespace {
glm::vec3 falseColour(double t) {  // black -> blue -> green -> yellow -> red -> white
  static const glm::vec3 stops[] = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {1, 1, 1}};
  t = std::clamp(t, 0.0, 1.0) * 5;
  int i = std::min(int(t), 4);
  return glm::mix(stops[i], stops[i + 1], float(t - i));
}
}  // namespace

void writeDifferenceHeatmap(const std::string& path, const Image& a, const Image& b, double scale) {
  if (scale <= 0) scale = std::max(compareImages(a, b).maxAbsDifference, 1e-30);
  Image heat;
  heat.width = a.width;
  heat.height = a.height;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    glm::vec4 d = glm::abs(a.pixels[i] - b.pixels[i]);
    double m = std::max({d.x, d.y, d.z});
    glm::vec3 c = std::isfinite(m) ? falseColour(m / scale) : glm::vec3(1, 0, 1);  // magenta: not finite
    heat.pixels.push_back(glm::vec4(c, 1));
  }
  writePng(path, heat, /*toneMap=*/false);
}

}  // namespace manylight
