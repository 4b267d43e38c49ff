#include "render/flip.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace manylight {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The paper's constants: the colour exponent, the cut-off and target of the error's compression, the
// feature detectors' width in degrees and the feature exponent.
constexpr double kColorExponent = 0.7, kCompressFrom = 0.4, kCompressTo = 0.95, kFeatureWidth = 0.082,
                 kFeatureExponent = 0.5;

using Vec = glm::dvec3;

// Linear sRGB (D65) to CIE XYZ, and back.
Vec xyzOf(Vec rgb) {
  const glm::dmat3 m(0.4123907992659595, 0.2126390058715104, 0.0193308187155918,   // column R
                     0.3575843393838780, 0.7151686787677559, 0.1191947797946260,   // column G
                     0.1804807884018343, 0.0721923153607337, 0.9505321522496606);  // column B
  return m * rgb;
}
Vec rgbOf(Vec xyz) {
  const glm::dmat3 m(3.2409699419045213, -0.9692436362808798, 0.0556300796969936,
                     -1.5373831775700935, 1.8759675015077206, -0.2039769588889765,
                     -0.4986107602930033, 0.0415550574071756, 1.0569715142428784);
  return m * xyz;
}
const Vec kWhite = xyzOf(Vec(1.0));  // D65: the XYZ of linear RGB white

// YCxCz: CIELAB's opponent axes taken linearly (no cube root), so that filtering stays linear.
Vec ycxczOf(Vec xyz) {
  const Vec n = xyz / kWhite;
  return Vec(116 * n.y - 16, 500 * (n.x - n.y), 200 * (n.y - n.z));
}
Vec xyzOfYcxcz(Vec c) {
  const double y = (c.x + 16) / 116;
  return Vec(y + c.y / 500, y, y - c.z / 200) * kWhite;
}

double labF(double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116; }
Vec labOf(Vec xyz) {
  const Vec n = glm::abs(xyz) / kWhite;
  const double fx = labF(n.x), fy = labF(n.y), fz = labF(n.z);
  return Vec(116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz));
}
// Hunt's effect: chroma is seen in proportion to lightness.
Vec huntAdjusted(Vec lab) { return Vec(lab.x, 0.01 * lab.x * lab.y, 0.01 * lab.x * lab.z); }
double hyab(Vec a, Vec b) { return std::abs(a.x - b.x) + std::hypot(a.y - b.y, a.z - b.z); }

// A square kernel of side 2 radius + 1 with a value per channel.
struct Kernel {
  int radius = 0;
  std::vector<Vec> weights;
  Vec at(int dx, int dy) const { return weights[size_t(dy + radius) * (2 * radius + 1) + dx + radius]; }
};

// The contrast sensitivity of each opponent channel (achromatic, red-green, blue-yellow) as a sum of two
// Gaussians over the distance in degrees, sampled at the pixels and normalised to sum to one.
Kernel contrastSensitivity(double ppd) {
  const Vec a1(1, 1, 34.1), b1(0.0047, 0.0053, 0.04), a2(0, 0, 13.5), b2(1e-5, 1e-5, 0.025);
  const double widest = 0.04;  // the largest b: 3 standard deviations of its Gaussian
  Kernel k;
  k.radius = int(std::ceil(3 * std::sqrt(widest / (2 * kPi * kPi)) * ppd));
  Vec sum(0);
  for (int y = -k.radius; y <= k.radius; ++y)
    for (int x = -k.radius; x <= k.radius; ++x) {
      const double d2 = (double(x) * x + double(y) * y) / (ppd * ppd);
      Vec w;
      for (int c = 0; c < 3; ++c)
        w[c] = a1[c] * std::sqrt(kPi / b1[c]) * std::exp(-kPi * kPi * d2 / b1[c]) +
               a2[c] * std::sqrt(kPi / b2[c]) * std::exp(-kPi * kPi * d2 / b2[c]);
      k.weights.push_back(w);
      sum += w;
    }
  for (Vec& w : k.weights) w /= sum;
  return k;
}

// Edge (first derivative of a Gaussian) or point (second derivative) detectors along x (channel 0) and
// y (channel 1), their positive weights scaled to sum to 1 and their negative ones to -1.
Kernel featureDetector(double ppd, bool points) {
  const double sigma = 0.5 * kFeatureWidth * ppd;
  Kernel k;
  k.radius = int(std::ceil(3 * sigma));
  Vec positive(0), negative(0);
  for (int y = -k.radius; y <= k.radius; ++y)
    for (int x = -k.radius; x <= k.radius; ++x) {
      const double g = std::exp(-(double(x) * x + double(y) * y) / (2 * sigma * sigma));
      const Vec w = points ? Vec((x * x / (sigma * sigma) - 1) * g, (y * y / (sigma * sigma) - 1) * g, 0)
                           : Vec(-x * g, -y * g, 0);
      k.weights.push_back(w);
      for (int c = 0; c < 2; ++c) (w[c] > 0 ? positive[c] : negative[c]) += std::abs(w[c]);
    }
  for (Vec& w : k.weights)
    for (int c = 0; c < 2; ++c)
      if (w[c] != 0) w[c] /= w[c] > 0 ? positive[c] : negative[c];
  return k;
}

// Per channel, with the image's border pixels repeated outside it.
std::vector<Vec> convolve(const std::vector<Vec>& image, uint32_t width, uint32_t height, const Kernel& k) {
  std::vector<Vec> out(image.size(), Vec(0));
  for (int y = 0; y < int(height); ++y)
    for (int x = 0; x < int(width); ++x) {
      Vec sum(0);
      for (int dy = -k.radius; dy <= k.radius; ++dy) {
        const int yy = std::clamp(y + dy, 0, int(height) - 1);
        for (int dx = -k.radius; dx <= k.radius; ++dx)
          sum += k.at(dx, dy) * image[size_t(yy) * width + std::clamp(x + dx, 0, int(width) - 1)];
      }
      out[size_t(y) * width + x] = sum;
    }
  return out;
}

// An image's pixels in YCxCz, from its tone-mapped display values.
std::vector<Vec> opponentOf(const Image& image) {
  std::vector<Vec> out;
  out.reserve(image.pixels.size());
  for (const glm::vec4& p : image.pixels)
    out.push_back(ycxczOf(xyzOf(Vec(previewToneMap(p.x), previewToneMap(p.y), previewToneMap(p.z)))));
  return out;
}

// What the colour term compares: the filtered image, clamped to displayable RGB, in Hunt-adjusted L*a*b*.
std::vector<Vec> perceivedColors(const std::vector<Vec>& opponent, uint32_t width, uint32_t height, const Kernel& csf) {
  std::vector<Vec> filtered = convolve(opponent, width, height, csf);
  for (Vec& c : filtered) c = huntAdjusted(labOf(xyzOf(glm::clamp(rgbOf(xyzOfYcxcz(c)), 0.0, 1.0))));
  return filtered;
}

// The largest colour error, the exponentiated distance between green and blue, that the error's
// compression is relative to.
const double kGreenToBlue =
    std::pow(hyab(huntAdjusted(labOf(xyzOf(Vec(0, 1, 0)))), huntAdjusted(labOf(xyzOf(Vec(0, 0, 1))))), kColorExponent);

double compressedColorError(double distance) {
  const double e = std::pow(distance, kColorExponent), knee = kCompressFrom * kGreenToBlue;
  return e < knee ? e * kCompressTo / knee : kCompressTo + (e - knee) / (kGreenToBlue - knee) * (1 - kCompressTo);
}

// The lightness in [0, 1] the feature detectors look at (YCxCz's Y, unfiltered).
std::vector<Vec> lightness(const std::vector<Vec>& opponent) {
  std::vector<Vec> out;
  for (const Vec& c : opponent) out.push_back(Vec((c.x + 16) / 116, (c.x + 16) / 116, 0));
  return out;
}

double magnitude(Vec v) { return std::hypot(v.x, v.y); }

}  // namespace

double FlipMaps::mean() const {
  double sum = 0;
  for (float v : flip) sum += v;
  return flip.empty() ? 0 : sum / double(flip.size());
}

FlipMaps flipMaps(const Image& test, const Image& reference, double ppd) {
  if (test.width != reference.width || test.height != reference.height)
    throw std::runtime_error("FLIP: the images differ in size");
  const uint32_t w = reference.width, h = reference.height;
  const std::vector<Vec> testOpponent = opponentOf(test), referenceOpponent = opponentOf(reference);
  const Kernel csf = contrastSensitivity(ppd);
  const std::vector<Vec> testColors = perceivedColors(testOpponent, w, h, csf),
                         referenceColors = perceivedColors(referenceOpponent, w, h, csf);
  const Kernel edges = featureDetector(ppd, false), points = featureDetector(ppd, true);
  const std::vector<Vec> testLightness = lightness(testOpponent), referenceLightness = lightness(referenceOpponent);
  const std::vector<Vec> testEdges = convolve(testLightness, w, h, edges), referenceEdges = convolve(referenceLightness, w, h, edges);
  const std::vector<Vec> testPoints = convolve(testLightness, w, h, points),
                         referencePoints = convolve(referenceLightness, w, h, points);
  FlipMaps maps;
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    const double color = compressedColorError(hyab(testColors[i], referenceColors[i]));
    const double difference = std::max(std::abs(magnitude(testEdges[i]) - magnitude(referenceEdges[i])),
                                       std::abs(magnitude(testPoints[i]) - magnitude(referencePoints[i])));
    const double feature = std::pow(difference / std::sqrt(2.0), kFeatureExponent);
    maps.color.push_back(float(color));
    maps.feature.push_back(float(feature));
    maps.flip.push_back(float(std::pow(color, 1 - feature)));
  }
  return maps;
}

}  // namespace manylight
