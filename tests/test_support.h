// Shared by the tests: one validated Vulkan context per test binary, and a fixture that fails any test
// during which the validation layer reported an error.
#pragma once
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "render/image.h"
#include "gpu/programs.h"
#include "render/render_output.h"
#include "gpu/vulkan_context.h"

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

// Means of block x block tiles (the image's size divided by block, rounded down).
Image tileMeans(const Image& image, uint32_t block);

double imageMean(const Image& image, int channel = -1);  // -1: mean of r, g, b
double rmse(const Image& a, const Image& b);
bool allFinite(const Image& image);

}  // namespace manylight::test
