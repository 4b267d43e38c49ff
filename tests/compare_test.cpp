// Image metrics (image_compare.h) on synthetic images whose answers are known.
#include <cmath>
#include <random>

#include "render/flip.h"
#include "render/image_compare.h"
#include "test_support.h"

namespace manylight::test {
namespace {

Image constant(uint32_t w, uint32_t h, glm::vec3 c) { return {w, h, std::vector<glm::vec4>(size_t(w) * h, glm::vec4(c, 1))}; }

TEST(Compare, ConstantOffset) {
  Image ref = constant(4, 3, glm::vec3(1, 2, 4)), a = constant(4, 3, glm::vec3(1.5, 2.5, 4.5));
  ImageDifference d = compareImages(a, ref);
  EXPECT_NEAR(d.rmse, 0.5, 1e-9);
  double expectedRel = (0.25 / (1 + kRelMseEpsilon) + 0.25 / (4 + kRelMseEpsilon) + 0.25 / (16 + kRelMseEpsilon)) / 3;
  EXPECT_NEAR(d.relMse, expectedRel, 1e-9);
  EXPECT_NEAR(d.meanRatio[0], 1.5, 1e-9);
  EXPECT_NEAR(d.meanRatio[1], 1.25, 1e-9);
  EXPECT_NEAR(d.meanRatio[2], 1.125, 1e-9);
  EXPECT_NEAR(d.maxAbsDifference, 0.5, 1e-9);
}

TEST(Compare, SingleBadPixel) {
  Image ref = constant(10, 10, glm::vec3(1)), a = ref;
  a.pixels[37].y = 7;  // one channel of one pixel off by 6
  ImageDifference d = compareImages(a, ref);
  EXPECT_NEAR(d.rmse, std::sqrt(36.0 / 300.0), 1e-9);
  EXPECT_NEAR(d.maxAbsDifference, 6.0, 1e-9);
  EXPECT_EQ(d.maxAbsDifferencePixel, 37u);
  EXPECT_NEAR(d.meanRatio[1], 106.0 / 100.0, 1e-9);
  EXPECT_NEAR(d.meanRatio[0], 1.0, 1e-12);
}

TEST(Compare, ZeroImages) {
  Image zero = constant(5, 5, glm::vec3(0));
  ImageDifference same = compareImages(zero, zero);
  EXPECT_EQ(same.rmse, 0.0);
  EXPECT_EQ(same.relMse, 0.0);
  EXPECT_TRUE(std::isnan(same.meanRatio[0])) << "the ratio to a black reference is undefined, not 1";
  ImageDifference lit = compareImages(constant(5, 5, glm::vec3(0.1f)), zero);
  EXPECT_NEAR(lit.relMse, 0.01 / kRelMseEpsilon, 1e-6);  // epsilon keeps it finite
}

TEST(Compare, NonFinitePixelsAreCountedAndLeftOut) {
  Image ref = constant(2, 2, glm::vec3(1)), a = ref;
  a.pixels[0].x = NAN;
  a.pixels[1].z = INFINITY;
  ImageDifference d = compareImages(a, ref);
  EXPECT_EQ(d.nonFinitePixels, 2u);
  EXPECT_EQ(d.rmse, 0.0);
}

// The largest relMSE terms name the pixel channels where the error sits, in order, with their shares:
// a dark pixel off by a little outweighs a bright one off by more (the relative metric).
TEST(Compare, LargestTermsAreTheErrorsPixelsInOrder) {
  Image ref = constant(8, 4, glm::vec3(1)), a = ref;
  ref.pixels[5].z = 0.1f;
  a.pixels[5].z = 0.6f;  // (0.5)^2 / (0.01 + 0.01) = 12.5
  a.pixels[20].x = 4;    // 3^2 / (1 + 0.01) = 8.9
  a.pixels[30].y = 1.1f; // 0.01 / 1.01
  a.pixels[9].x = NAN;   // left out, as compareImages leaves it
  std::vector<RelMseTerm> top = largestRelMseTerms(a, ref, 2);
  ASSERT_EQ(top.size(), 2u);
  EXPECT_EQ(top[0].pixel, 5u);
  EXPECT_EQ(top[0].channel, 2);
  EXPECT_FLOAT_EQ(top[0].a, 0.6f);
  EXPECT_FLOAT_EQ(top[0].b, 0.1f);
  EXPECT_EQ(top[1].pixel, 20u);
  EXPECT_EQ(top[1].channel, 0);
  const double t0 = 0.25 / (0.01 + kRelMseEpsilon), t1 = 9 / (1 + kRelMseEpsilon), t2 = 0.01 / (1 + kRelMseEpsilon);
  EXPECT_NEAR(top[0].share, t0 / (t0 + t1 + t2), 1e-5);
  EXPECT_NEAR(top[1].share, t1 / (t0 + t1 + t2), 1e-5);
  // The shares are of the same sum compareImages averages.
  EXPECT_NEAR((t0 + t1 + t2) / (3.0 * 31), compareImages(a, ref).relMse, 1e-6);
  EXPECT_EQ(largestRelMseTerms(a, ref, 1000).size(), 3u * 31);
}

TEST(Compare, SizesMustMatch) {
  EXPECT_THROW(compareImages(constant(2, 2, glm::vec3(1)), constant(2, 3, glm::vec3(1))), std::runtime_error);
}

// Four renders 1.1 +- 0.05 of a reference of 1 (a bias of 0.1, deviations +0.05, -0.05, +0.05, -0.05): by
// hand, their mean 1.1, sample variance 4 x 0.0025 / 3, and the squared bias (0.1^2 less the mean's own
// noise, variance / 4), each over 1 + epsilon.
TEST(Compare, BiasAndVarianceOfRendersAgainstAReferenceByHand) {
  const Image ref = constant(3, 2, glm::vec3(1));
  std::vector<Image> renders;
  for (float d : {0.05f, -0.05f, 0.05f, -0.05f}) renders.push_back(constant(3, 2, glm::vec3(1.1f + d)));
  const BiasVariance bv = biasAndVariance(renders, ref);
  const double variance = 4 * 0.0025 / 3;
  EXPECT_EQ(bv.renders, 4u);
  EXPECT_NEAR(bv.variance, variance / (1 + kRelMseEpsilon), 1e-6);
  EXPECT_NEAR(bv.squaredBias, (0.01 - variance / 4) / (1 + kRelMseEpsilon), 1e-6);
  EXPECT_NEAR(bv.meanRatio[1], 1.1, 1e-6);
  EXPECT_THROW(biasAndVariance({renders[0]}, ref), std::runtime_error);
  EXPECT_THROW(biasAndVariance(renders, constant(2, 2, glm::vec3(1))), std::runtime_error);
}

// Many pixels of renders with a known bias b and noise sigma: the estimates recover b^2 and sigma^2 (in
// relMSE's units), and the bias of an unbiased estimator reads near 0 (its own noise taken out, not left
// in as (N - 1)/N of a render's variance would be). Their sum equals the renders' mean relMSE: the mean
// of (x - r)^2 is (m - r)^2 + (N - 1)/N s^2.
TEST(Compare, BiasAndVarianceRecoverAKnownBiasAndNoise) {
  const uint32_t w = 64, h = 64, n = 8;
  const double sigma = 0.2;
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, float(sigma));
  const Image ref = constant(w, h, glm::vec3(2));
  const double weight = 1 / (4 + kRelMseEpsilon);
  for (double bias : {0.0, 0.1}) {
    std::vector<Image> renders;
    double meanRelMse = 0;
    for (uint32_t i = 0; i < n; ++i) {
      Image r = ref;
      for (glm::vec4& p : r.pixels)
        for (int c = 0; c < 3; ++c) p[c] += float(bias) + noise(rng);
      meanRelMse += compareImages(r, ref).relMse / n;
      renders.push_back(r);
    }
    const BiasVariance bv = biasAndVariance(renders, ref);
    EXPECT_NEAR(bv.variance, sigma * sigma * weight, 0.03 * sigma * sigma * weight) << bias;
    EXPECT_NEAR(bv.squaredBias, bias * bias * weight, 0.02 * sigma * sigma * weight) << bias;
    EXPECT_NEAR(bv.expectedRelMse(), meanRelMse, 1e-5 * meanRelMse) << bias;
  }
}

// FLIP of uniform images, by hand: a uniform image has no edges or points (feature term 0) and the
// normalised contrast filters leave it as it is, so FLIP is the compressed HyAB distance of the two
// colours in Hunt-adjusted L*a*b*. With L* of a grey of linear display value Y = 116 Y^(1/3) - 16 and
// green and blue 203.3 apart (cmax = 203.3^0.7 = 41.277):
//   black against white: 100^0.7 = 25.12 > 0.4 cmax, so 0.95 + (25.12 - 16.51) / (41.28 - 16.51) x 0.05 = 0.9674;
//   display 0.5 against 0.4: L* 76.069 and 69.470, 6.600^0.7 = 3.747 < 0.4 cmax, so 3.747 x 0.95 / 16.51 = 0.2156.
// Image values are tone-mapped first (previewToneMap): 4 is display 1; 0.898979 is 0.5, 0.625864 is 0.4.
TEST(Flip, UniformImagesByHand) {
  auto flipOf = [](float a, float b) {
    const FlipMaps m = flipMaps(constant(12, 10, glm::vec3(a)), constant(12, 10, glm::vec3(b)));
    for (float f : m.feature) EXPECT_NEAR(f, 0.0f, 1e-6f);
    for (float f : m.flip) EXPECT_NEAR(f, m.flip.front(), 1e-6f);
    return m.mean();
  };
  EXPECT_NEAR(flipOf(0.0f, 4.0f), 0.9674, 2e-4);
  EXPECT_NEAR(flipOf(4.0f, 0.0f), 0.9674, 2e-4);
  EXPECT_NEAR(flipOf(0.898979f, 0.625864f), 0.2156, 2e-4);
  EXPECT_EQ(flipOf(0.7f, 0.7f), 0.0);
  EXPECT_THROW(flipMaps(constant(2, 2, glm::vec3(1)), constant(2, 3, glm::vec3(1))), std::runtime_error);
}

// The contrast filters: black and white checks of one pixel, against the grey of their mean display
// value, are seen as grey (the eye cannot resolve them at 67 pixels per degree), while checks of 16
// pixels differ from it as black and white do (by hand, away from edges: 0.958 for black, 0.531 for
// white against that grey). The feature term is largest at the coarse checks' edges, and raises FLIP
// above its colour term; every pixel's FLIP is colour^(1 - feature).
TEST(Flip, FineChecksAreSeenAsTheirMeanAndEdgesCountMore) {
  const uint32_t size = 64;
  auto checks = [&](uint32_t side) {
    Image image = constant(size, size, glm::vec3(0));
    for (uint32_t y = 0; y < size; ++y)
      for (uint32_t x = 0; x < size; ++x)
        if (((x / side) + (y / side)) % 2) image.pixels[y * size + x] = glm::vec4(4, 4, 4, 1);
    return image;
  };
  const Image grey = constant(size, size, glm::vec3(0.898979f));  // display 0.5
  const FlipMaps fine = flipMaps(checks(1), grey), coarse = flipMaps(checks(16), grey);
  auto meanOf = [](const std::vector<float>& v) {
    double sum = 0;
    for (float x : v) sum += x;
    return sum / v.size();
  };
  RecordProperty("fine_color", std::to_string(meanOf(fine.color)));
  RecordProperty("coarse_color", std::to_string(meanOf(coarse.color)));
  EXPECT_LT(meanOf(fine.color), 0.5 * meanOf(coarse.color));
  EXPECT_NEAR(coarse.color[size * 8 + 8], 0.958, 0.005);   // inside a black check
  EXPECT_NEAR(coarse.color[size * 8 + 24], 0.531, 0.005);  // inside a white one
  double edgeFeature = 0;
  for (size_t i = 0; i < coarse.flip.size(); ++i) {
    EXPECT_NEAR(coarse.flip[i], std::pow(coarse.color[i], 1 - coarse.feature[i]), 1e-5);
    EXPECT_GE(coarse.flip[i], coarse.color[i] - 1e-6f);
    const uint32_t x = i % size;
    if (x == 15 || x == 16) edgeFeature = std::max(edgeFeature, double(coarse.feature[i]));
  }
  RecordProperty("edge_feature", std::to_string(edgeFeature));
  EXPECT_GT(edgeFeature, 2 * coarse.feature[size * 8 + 8]);  // the middle of a check
}

}  // namespace
}  // namespace manylight::test
