// Shared by the tests: one validated Vulkan context per test binary, and a fixture that fails any test
// during which the validation layer reported an error.
#pragma once
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "gpu/programs.h"
#include "gpu/vulkan_context.h"
#include "render/image.h"
#include "render/many_light/pipeline.h"
#include "render/methods/run_method.h"
#include "render/render_output.h"
#include "render/settings/render_settings.h"
#include "scene/gpu_scene.h"

namespace manylight::test {

VulkanContext& context();        // created on first use, validation always on
PipelineLibrary& pipelines();

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;  // fails the test on any validation error reported since SetUp

 private:
  uint32_t errorsBefore_ = 0;
};

// A fresh directory for this test's files, under the build tree. It is emptied first, and tests run in
// parallel processes: every test needs a name of its own.
std::string tempDir(const std::string& name);

// The bundled scenes, by file name: scenePath("cornell-box.gltf").
std::string scenePath(const std::string& name);
inline const std::string kCornell = scenePath("cornell-box.gltf");
inline const std::string kCornerLight = scenePath("corner-light.gltf");
inline const std::string kColoredCorner = scenePath("colored-corner.gltf");

// The Cornell box with a second light: a point light 15 cm from the middle of its red wall, so that much
// of the indirect light is red. Written under tempDir(tag) (tests run in parallel processes).
std::string cornellWithLightNearRedWall(const std::string& tag);

// Every render a test makes must be clean: no sample dropped as non-finite, none negative, and no
// non-finite pixel in the image.
void expectCleanRender(const RenderOutput& out);

// A many-light method's settings with `lights` virtual lights, the rest at its preset's defaults.
RenderSettings manyLightSettings(uint32_t lights, Method preset = Method::Vpl);
// The plan of a many-light render of `settings` at width x height in `scene` (tests that set what no
// option sets: the light chunks' capacity, caustics left out).
ManyLightPlan manyLightPlan(const GpuScene& scene, RenderSettings settings, uint32_t width, uint32_t height);
// One render (no iterations) of the settings' method, pt or many-light, at width x height.
RenderOutput renderSettings(GpuScene& scene, RenderSettings settings, uint32_t width, uint32_t height);

// runMethod of render options written as on the command line ("--method vpl --lights 256"), at width x
// height (its plan printed nowhere).
MethodRun runArgs(GpuScene& scene, const std::string& args, uint32_t width, uint32_t height,
                  PipelineLibrary& library = pipelines());

// The brute-force image's settings for a many-light light selection: the same settings (the same light
// set), every light gathered.
RenderSettings everyLight(RenderSettings s);

// What `f` throws as a UsageError, or "" where it throws none.
std::string usageErrorOf(const std::function<void()>& f);

// Means of block x block tiles (the image's size divided by block, rounded down).
Image tileMeans(const Image& image, uint32_t block);

// The one-sample t statistic of independent estimates of an image (`trials`, e.g. tile means of renders
// of other choice seeds) against `expected`, at its worst tile and channel: |mean - expected| over the
// standard error of the mean (plus 1e-6 of the mean, so a noiseless tile that matches gives 0).
struct WorstT {
  double t = 0;
  uint32_t tile = 0;
  int channel = 0;
  double mean = 0, expected = 0;
};
WorstT worstTileT(const std::vector<Image>& trials, const Image& expected);
// The same for two sets of independent estimates of one image (Welch's t of their means): `expected` is
// b's mean.
WorstT worstTileT(const std::vector<Image>& a, const std::vector<Image>& b);
std::ostream& operator<<(std::ostream& out, const WorstT& w);

double imageMean(const Image& image, int channel = -1);  // -1: mean of r, g, b
double rmse(const Image& a, const Image& b);
bool allFinite(const Image& image);

}  // namespace manylight::test
