// Progressive rendering: iterations of their own seeds averaged, the budgets that stop them, and the error
// they estimate from two halves checked against the true error.
#include <gtest/gtest.h>

#include "scene/gltf_loader.h"
#include "render/image_compare.h"
#include "render/progressive.h"
#include "test_support.h"

namespace manylight::test {
namespace {

class Progressive : public GpuTest {
 protected:
  static void SetUpTestSuite() { scene_ = new GpuScene(uploadScene(context(), loadGltf(kCornell))); }
  static void TearDownTestSuite() {
    destroyGpuScene(context(), *scene_);
    delete scene_;
  }
  static MethodRun render(const std::string& args, uint32_t size = 32) {
    MethodRun run = runArgs(*scene_, args, size, size);
    expectCleanRender(run.output);
    return run;
  }
  static const Image& reference() {  // 2048 spp: its own relMSE is ~1e-4, against errors of 1e-3 and more
    static const Image image = render("--method pt --spp 2048 --seed 77").output.image;
    return image;
  }
  static GpuScene* scene_;
};
GpuScene* Progressive::scene_ = nullptr;

TEST_F(Progressive, IterationsAreTheMeanOfRendersWithTheirOwnSeeds) {
  MethodRun two = render("--method pt --spp 2 --seed 5 --iterations 2");
  Image a = render("--method pt --spp 2 --seed 5").output.image;
  // Iteration 1: its own seed, and the run's pixel jitter after the 2 points iteration 0 took.
  RenderSettings second = parseRenderSettings("--method pt --spp 2 --width 32 --height 32");
  second.frame.seed = iterationSeed(5, 1);
  second.iteration = ProgressiveIteration{1, 5};
  Image b = renderSettings(*scene_, second, 32, 32).image;
  for (size_t i = 0; i < a.pixels.size(); i += 17)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(two.output.image.pixels[i][c], 0.5f * (a.pixels[i][c] + b.pixels[i][c]), 1e-5f);
  EXPECT_EQ(two.output.samplesPerPixel, 4u);
  EXPECT_EQ(two.output.methodStats["progressive"]["iterations"], 2);
  EXPECT_EQ(iterationSeed(5, 0), 5u);  // one iteration is the plain render
}

// The iterations' pixel samples together are stratified: where only the jitter varies (emission seen
// directly, --max-depth 1: the light's edge pixels), 64 iterations of 1 spp are far closer to the
// converged image than the mean of 64 independent renders (their own pixel seeds, as merged renders
// have). RMSE, not relMSE: relMSE is ruled by the pixels the light barely covers, which 64 samples hit
// once or not at all, stratified or not.
TEST_F(Progressive, IterationsStratifyTheirPixelSamples) {
  const std::string emission = "--method pt --max-depth 1 --spp 1";
  const Image converged = render("--method pt --max-depth 1 --spp 4096 --seed 99").output.image;
  const double stratified = compareImages(render(emission + " --iterations 64").output.image, converged).rmse;
  Image independent = blackImage(32, 32);
  for (uint32_t seed = 1; seed <= 64; ++seed)
    addScaled(independent, render(emission + " --seed " + std::to_string(seed)).output.image, 1.0 / 64);
  const double unstratified = compareImages(independent, converged).rmse;
  EXPECT_GT(unstratified, 0) << "the light's edges must vary with the jitter";
  EXPECT_LT(stratified, 0.6 * unstratified) << stratified << " against " << unstratified;
}

TEST_F(Progressive, TheEstimatedErrorMatchesTheTrueError) {
  for (uint32_t iterations : {8u, 32u}) {
    MethodRun run = render("--method pt --spp 2 --seed 9 --iterations " + std::to_string(iterations));
    const double estimated = run.output.methodStats["progressive"]["estimated_rel_mse"];
    const double truth = compareImages(run.output.image, reference()).relMse;
    EXPECT_GT(estimated, 0.5 * truth) << iterations << " iterations";
    EXPECT_LT(estimated, 2.0 * truth) << iterations << " iterations";
  }
}

// A heavy tail's rare sample lands in one half and inflates the mean with it: 100 iterations a half of a
// pixel worth 0.4, one of which drew 4000 (a caustic path). The mean of the two halves is then 20.4, a
// relMSE term of 20^2 / (0.4^2 + 0.01) = 2353 a channel; dividing by the mean's square, the estimate
// saw 0.96 of it. Divided by twice the lesser half's square it sees 615: within 4x of the truth. Halves
// that agree within a factor of 3 are estimated as before, with the mean.
TEST(ProgressiveEstimate, ARareHugeSampleInOneHalfIsSeenNotHidden) {
  const uint32_t iterations = 100, size = 16;
  const double value = 0.4, firefly = 4000;
  Image even = blackImage(size, size), odd = blackImage(size, size);
  for (size_t i = 0; i < even.pixels.size(); ++i) {
    const float wobble = 0.01f * float(i % 7);  // halves that differ a little, everywhere
    even.pixels[i] = glm::vec4(glm::vec3(iterations * (value + wobble)), 1);
    odd.pixels[i] = glm::vec4(glm::vec3(iterations * (value - wobble)), 1);
  }
  const double calm = estimatedRelMse(even, iterations, odd, iterations);
  double expected = 0;
  for (size_t i = 0; i < even.pixels.size(); ++i) {
    const double a = value + 0.01 * (i % 7), b = value - 0.01 * (i % 7);
    expected += 3 * (a - b) * (a - b) / 4 / (value * value + kRelMseEpsilon);
  }
  EXPECT_NEAR(calm, expected / (3.0 * even.pixels.size()), 1e-6 * calm);

  even.pixels[37] += glm::vec4(glm::vec3(firefly), 0);
  Image mean = blackImage(size, size), truth = blackImage(size, size);
  addScaled(mean, even, 0.5 / iterations);
  addScaled(mean, odd, 0.5 / iterations);
  for (glm::vec4& p : truth.pixels) p = glm::vec4(glm::vec3(value), 1);
  const double trueError = compareImages(mean, truth).relMse;
  const double estimate = estimatedRelMse(even, iterations, odd, iterations);
  EXPECT_GT(estimate, 0.2 * trueError) << estimate << " against " << trueError;
  EXPECT_LT(estimate, trueError);
}

// What a time budget guarantees at any speed: the run stops after the iteration that crosses it, and
// not later (the iteration before ended inside the budget).
TEST_F(Progressive, TimeBudgetStopsAfterTheIterationThatCrossesIt) {
  RenderSettings settings = parseRenderSettings("--method pt --spp 16 --time 0.5 --width 32 --height 32");
  std::vector<double> ends;
  MethodCallbacks callbacks;
  callbacks.observe = [&](const Image&, double seconds, uint32_t) { ends.push_back(seconds); };
  MethodRun run = runMethod(settings, context(), pipelines(), *scene_, callbacks);
  const nlohmann::json& p = run.output.methodStats["progressive"];
  EXPECT_EQ(p["stopped_by"], "time");
  ASSERT_EQ(ends.size(), p["iterations"].get<size_t>());
  EXPECT_GE(ends.back(), 0.5);
  if (ends.size() >= 2) {
    EXPECT_LT(ends[ends.size() - 2], 0.5) << "it went on past the iteration that crossed the budget";
  }
  EXPECT_GE(run.output.wallMs, 500.0);
}

TEST_F(Progressive, TargetErrorStopsWhenTheEstimateCrossesItAndTheTrueErrorIsNear) {
  const double target = 0.01;
  MethodRun run = render("--method pt --spp 2 --seed 11 --target-error 0.01");
  const nlohmann::json& p = run.output.methodStats["progressive"];
  EXPECT_EQ(p["stopped_by"], "target error");
  const double estimate = p["estimated_rel_mse"], standardError = p["estimated_rel_mse_standard_error"];
  EXPECT_GT(standardError, 0.0);
  EXPECT_LE(estimate + kTargetStandardErrors * standardError, target);  // below it by its own noise
  EXPECT_GE(p["iterations"].get<uint32_t>(), kMinEstimateIterations);
  const double truth = compareImages(run.output.image, reference()).relMse;
  EXPECT_LT(truth, 2.0 * target);
  EXPECT_GT(truth, 0.25 * target);  // it stopped when it got there, not long after
}

// The estimate's standard error is the spread of its pixels' terms: halves 1 +- d (one iteration each)
// give a pixel (2d)^2 / 4 over 1 + epsilon, here d = 0.2 on every other pixel and 0 on the rest.
TEST(ProgressiveEstimate, ItsStandardErrorIsTheSpreadOfItsPixelsTerms) {
  const uint32_t pixels = 64;
  Image even = blackImage(8, 8), odd = blackImage(8, 8);
  for (uint32_t i = 0; i < pixels; ++i) {
    const float d = i % 2 ? 0.2f : 0.0f;
    even.pixels[i] = glm::vec4(1 + d, 1 + d, 1 + d, 1);
    odd.pixels[i] = glm::vec4(1 - d, 1 - d, 1 - d, 1);
  }
  const RelMseEstimate estimate = estimateRelMseOfHalves(even, 1, odd, 1);
  const double term = 0.2 * 0.2 / (1 + kRelMseEpsilon), mean = term / 2;
  EXPECT_NEAR(estimate.value, mean, 1e-6);
  // The terms are 0 and `term` in equal numbers: their spread is term / 2, with Bessel's correction.
  const double spread = (term / 2) * std::sqrt(double(pixels) / (pixels - 1));
  EXPECT_NEAR(estimate.standardError, spread / std::sqrt(double(pixels)), 1e-6);
  EXPECT_EQ(estimatedRelMse(even, 1, odd, 1), estimate.value);
}

// Compensated VPLs are unbiased: with a new light set every iteration their error keeps falling (about as
// 1 / iterations), where one light set's error would stay.
TEST_F(Progressive, CompensatedIterationsKeepConverging) {
  const std::string vpl = "--method vpl --lights 256 --compensate --seed 3";
  const double one = compareImages(render(vpl).output.image, reference()).relMse;
  const double sixteen = compareImages(render(vpl + " --iterations 16").output.image, reference()).relMse;
  EXPECT_LT(sixteen, 0.25 * one) << one << " -> " << sixteen;
}

}  // namespace
}  // namespace manylight::test
