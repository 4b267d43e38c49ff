// Shared by the tests: one validated Vulkan context per test binary, and a fixture that fails any test
// during which the validation layer reported an error.
#pragma once
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "image.h"
#include "programs.h"
#include "vulkan_context.h"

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

// A fresh directory for this test's files, under the build tree.
std::string tempDir(const std::string& name);

double imageMean(const Image& image, int channel = -1);  // -1: mean of r, g, b
double rmse(const Image& a, const Image& b);
bool allFinite(const Image& image);

}  // namespace manylight::test
