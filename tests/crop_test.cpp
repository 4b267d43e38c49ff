// --crop: a window of the frame renders the pixels the whole frame's render gives there (the same camera
// rays and the same random streams, keyed by the frame pixel), so windows that tile the frame make its
// image. The path tracer's windows are bit-identical; the many-light methods add some terms with float
// atomics (caustic splats, compensation paths' receivers, the near field), whose order of summation
// varies from one run to the next, so they agree to float rounding (measured: 6e-8 to 2.2e-7 of the
// brightest channel, recorded as properties). Row-column sampling draws its rows
// among a window's own pixels: another unbiased estimate of the same brute-force pixels.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/gltf_loader.h"
#include "test_support.h"

namespace manylight::test {
namespace {

constexpr uint32_t kWidth = 24, kHeight = 16;

struct Window {
  uint32_t x0, y0, x1, y1;
  std::string option() const {
    return " --crop " + std::to_string(x0) + "," + std::to_string(y0) + "," + std::to_string(x1) + "," + std::to_string(y1);
  }
};

// Windows that tile the 24x16 frame unevenly: a column, two rows of different heights, a single pixel.
const std::vector<Window> kTiles = {{0, 0, 7, 16}, {7, 0, 24, 5}, {7, 5, 23, 16}, {23, 5, 24, 16}};

Image windowOf(const Image& frame, const Window& w) {
  Image out{w.x1 - w.x0, w.y1 - w.y0, {}};
  for (uint32_t y = w.y0; y < w.y1; ++y)
    for (uint32_t x = w.x0; x < w.x1; ++x) out.pixels.push_back(frame.pixels[y * frame.width + x]);
  return out;
}

class Crop : public GpuTest {
 protected:
  // The largest difference between a window's pixels and the whole frame's there, relative to the
  // frame's brightest channel (every channel of every pixel, the error estimate layers not included).
  double largestDifference(GpuScene& scene, const std::string& args) {
    const Image whole = runArgs(scene, args, kWidth, kHeight).output.image;
    double brightest = 0;
    for (const glm::vec4& p : whole.pixels) brightest = std::max({brightest, double(p.x), double(p.y), double(p.z)});
    EXPECT_GT(brightest, 0.0) << args;
    double largest = 0;
    uint32_t covered = 0;
    for (const Window& w : kTiles) {
      const RenderOutput out = runArgs(scene, args + w.option(), kWidth, kHeight).output;
      expectCleanRender(out);
      EXPECT_EQ(out.image.width, w.x1 - w.x0) << args << w.option();
      EXPECT_EQ(out.image.height, w.y1 - w.y0) << args << w.option();
      const Image expected = windowOf(whole, w);
      for (size_t i = 0; i < expected.pixels.size() && i < out.image.pixels.size(); ++i, ++covered)
        for (int c = 0; c < 3; ++c)
          largest = std::max(largest, std::abs(double(out.image.pixels[i][c]) - double(expected.pixels[i][c])) / brightest);
    }
    EXPECT_EQ(covered, kWidth * kHeight);
    return largest;
  }
};

TEST_F(Crop, ThePathTracersWindowsAreTheWholeFramesPixels) {
  GpuScene scene = uploadScene(context(), loadGltf(kCornell));
  EXPECT_EQ(largestDifference(scene, "--method pt --spp 4"), 0.0);
  EXPECT_EQ(largestDifference(scene, "--method pt --spp 2 --iterations 2"), 0.0);
}

// The corner light has near mirrors and caustic casters: windows of the light-traced caustics, of pixels
// that gather through a mirror, of compensation paths and of spherical lights.
TEST_F(Crop, TheManyLightMethodsWindowsAreTheWholeFramesPixels) {
  GpuScene scene = uploadScene(context(), loadGltf(kCornerLight));
  for (const char* args : {"--method vpl --lights 256", "--method vpl --lights 256 --compensate --spp 2",
                           "--method vsl --lights 256", "--method vpl --lights 256 --visibility shadow-map"}) {
    const double largest = largestDifference(scene, args);
    EXPECT_LT(largest, 1e-5) << args;
    char text[32];
    snprintf(text, sizeof text, "%.3g", largest);
    RecordProperty(args, text);
  }
}

// Row-column sampling in a window draws its rows among the window's pixels, so its image there is not
// the whole frame's draw; over independent choices (projection, clusters, representatives) its mean is
// still the brute-force image of the same light set in every channel of every 4x4 tile of both halves
// of the frame (t-tests, family-wise significance 1 %: 2 windows x 18 tiles x 3 channels).
TEST_F(Crop, RowColumnWindowsDrawTheirOwnRowsAndAverageToTheBruteForcePixels) {
  SceneLoadOptions options;
  options.camera = 1;  // the boxes, the light out of view
  GpuScene scene = uploadScene(context(), loadGltf(kCornell, options));
  const uint32_t size = 24, trials = 24;
  RenderSettings s = presetSettings(Method::RowColumn);
  s.manyLight.lights.count = 1024;
  s.manyLight.visibility.mode = VplVisibility::Ray;
  s.manyLight.direct.samples = 4;
  s.manyLight.rowColumn.rows = 64;
  s.manyLight.rowColumn.columns = 64;
  RenderSettings brute = s;
  brute.method = Method::Vpl;
  brute.manyLight.selection.selection = LightSelection::All;
  const Image frame = renderSettings(scene, brute, size, size).image;
  const double tCritical = 4.9;  // two-sided 0.01 / 108 with 23 degrees of freedom
  for (const Window& w : {Window{0, 0, 12, 24}, Window{12, 0, 24, 24}}) {
    s.frame.crop = PixelWindow{w.x0, w.y0, w.x1, w.y1};
    std::vector<Image> means;
    for (uint32_t t = 0; t < trials; ++t) {
      s.manyLight.rowColumn.choiceSeed = 1000 + t;
      const RenderOutput out = renderSettings(scene, s, size, size);
      expectCleanRender(out);
      ASSERT_EQ(out.image.width, 12u);
      means.push_back(tileMeans(out.image, 4));
    }
    const WorstT worst = worstTileT(means, tileMeans(windowOf(frame, w), 4));
    EXPECT_LT(worst.t, tCritical) << w.option() << ": " << worst;
    RecordProperty("worst_t" + std::to_string(w.x0), std::to_string(worst.t));
  }
}

TEST_F(Crop, AWindowOutsideTheFrameAndTheMethodsThatLookAtTheWholeFrameAreRefused) {
  GpuScene scene = uploadScene(context(), loadGltf(kCornell));
  auto refusal = [&](const std::string& args) { return usageErrorOf([&] { runArgs(scene, args, kWidth, kHeight); }); };
  EXPECT_NE(refusal("--method pt --crop 0,0,25,16").find("reaches outside the 24x16 frame"), std::string::npos);
  EXPECT_NE(refusal("--method pt --crop 4,0,4,16").find("the window is empty"), std::string::npos);
  EXPECT_NE(refusal("--method pt --crop 0,0,4").find("expected four integers"), std::string::npos);
  EXPECT_NE(refusal("--method auto --crop 0,0,8,8").find("--method auto"), std::string::npos);
}

}  // namespace
}  // namespace manylight::test
