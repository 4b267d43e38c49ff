// The renderer's size limits on lavapipe: every buffer is reached through its device address,
// so images and scenes whose buffers pass the 128 MiB descriptor limit (maxStorageBufferRange) render;
// what exceeds the device's largest buffer or its memory is refused before any work, with the numbers.
#include <cstdlib>
#include <filesystem>

#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "render/pt/path_tracer.h"
#include "test_support.h"
#include "gpu/vk_check.h"

namespace manylight::test {
namespace {

constexpr uint64_t kDescriptorLimit = 128ull << 20;  // lavapipe's maxStorageBufferRange

class Limits : public GpuTest {};

// Per-channel means of `bands` horizontal bands: a part of the image left black or shifted shows.
std::vector<glm::dvec3> bandMeans(const Image& image, uint32_t bands) {
  std::vector<glm::dvec3> means(bands, glm::dvec3(0));
  for (uint32_t y = 0; y < image.height; ++y)
    for (uint32_t x = 0; x < image.width; ++x)
      means[y * bands / image.height] += glm::dvec3(image.pixels[size_t(y) * image.width + x]);
  for (auto& m : means) m /= double(image.width) * image.height / bands;
  return means;
}

void expectSameBands(const Image& big, const Image& small, double tolerance) {
  auto a = bandMeans(big, 4), b = bandMeans(small, 4);
  for (int band = 0; band < 4; ++band)
    for (int c = 0; c < 3; ++c) {
      EXPECT_GT(b[band][c], 0.002) << "band " << band << " channel " << c << " is dark: the test would prove nothing";
      EXPECT_NEAR(a[band][c], b[band][c], tolerance * b[band][c]) << "band " << band << " channel " << c;
    }
}

PathTracerPlan directOnly(uint32_t spp, uint32_t width, uint32_t height) {
  PathTracerPlan s;
  s.width = width;
  s.height = height;
  s.samplesPerPixel = spp;
  s.maxDepth = 2;  // two segments, camera to surface to light: direct light only, low noise and cheap
  return s;
}

// DCI 4K (4096 x 2160): the accumulation buffer is 135 MiB. Resolving it needs several dispatches (more
// pixels than 65535 groups of 64), and every one of them must land where it belongs.
TEST_F(Limits, A4kFrameRendersEveryPixel) {
  Scene scene = loadGltf(kCornell);
  GpuScene g = uploadScene(context(), scene);
  ASSERT_GT(uint64_t(4096) * 2160 * sizeof(glm::vec4), kDescriptorLimit);
  RenderOutput big = renderPathTraced(context(), pipelines(), g, directOnly(1, 4096, 2160));
  RenderOutput small = renderPathTraced(context(), pipelines(), g, directOnly(16, 512, 270));
  expectCleanRender(big);
  expectCleanRender(small);
  // 64 one-sample pixels of the big frame against 16 samples of the small one's: same expectation.
  expectSameBands(big.image, small.image, 0.03);
  destroyGpuScene(context(), g);
}

std::string denseMesh(const std::string& dir, int triangles) {
  std::string path = dir + "/dense" + std::to_string(triangles) + ".gltf";
  std::string command = std::string("python3 ") + MANYLIGHT_SOURCE_DIR + "/tools/make_dense_mesh.py " + path +
                        " --triangles " + std::to_string(triangles) + " > /dev/null";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  return path;
}

// 4.4M triangles: the triangle buffer passes 128 MiB (the scene stopped at 3.7M triangles when that
// limit was applied; the BVH's 32-byte nodes stay below it). The same heightfield with 2k triangles must
// look the same.
TEST_F(Limits, AScenePastTheDescriptorLimitRendersAsItsCoarseVersion) {
  std::string dir = tempDir("limits-dense");
  Scene dense = loadGltf(denseMesh(dir, 4'400'000));
  Scene coarse = loadGltf(denseMesh(dir, 2'000));
  GpuScene g = uploadScene(context(), dense);
  EXPECT_GT(g.triangles.size, kDescriptorLimit);
  RenderOutput denseImage = renderPathTraced(context(), pipelines(), g, directOnly(64, 48, 48));
  destroyGpuScene(context(), g);
  g = uploadScene(context(), coarse);
  RenderOutput coarseImage = renderPathTraced(context(), pipelines(), g, directOnly(64, 48, 48));
  destroyGpuScene(context(), g);
  expectCleanRender(denseImage);
  expectSameBands(denseImage.image, coarseImage.image, 0.05);
}

// A buffer beyond the device's largest is refused before the allocation, naming it and both numbers.
TEST_F(Limits, AnImageTooBigForTheDeviceIsRefusedWithTheNumbers) {
  Scene scene = loadGltf(kCornell);
  GpuScene g = uploadScene(context(), scene);
  try {
    renderPathTraced(context(), pipelines(), g, directOnly(1, 16384, 16384));
    ADD_FAILURE() << "a 16384^2 accumulation (4 GiB) was accepted";
  } catch (const DeviceCapacityError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("'accumulation' needs 4096 MiB"), std::string::npos) << what;
    EXPECT_NE(what.find("largest buffer"), std::string::npos) << what;
  }
  // The VPL method holds the primary hits of as many samples as fit 1 GiB, at least one: 4096^2 holds
  // one (1.9 GiB), at 1 spp as at 16, and the per-pixel sums after them pass a 2 GiB heap: the buffers
  // allocated before the one refused must be given back.
  RenderSettings vpl = presetSettings(Method::Vpl);
  const uint64_t allocatedBefore = context().memory.current;
  if (context().info.deviceLocalHeapBytes < (2500ull << 20)) {
    for (uint32_t spp : {1u, 16u}) {
      vpl.frame.samplesPerPixel = spp;
      try {
        renderSettings(g, vpl, 4096, 4096);
        ADD_FAILURE() << "4096^2 of VPL buffers at " << spp << " spp was accepted on a "
                      << (context().info.deviceLocalHeapBytes >> 20) << " MiB heap";
      } catch (const DeviceCapacityError& e) {
        EXPECT_NE(std::string(e.what()).find("device-local heap"), std::string::npos) << e.what();
      }
    }
  }
  // One sample of 8192^2 is 7.3 GiB of primary hits: past the largest buffer, refused by name.
  vpl.frame.samplesPerPixel = 1;
  try {
    renderSettings(g, vpl, 8192, 8192);
    ADD_FAILURE() << "8192^2 of primary hits was accepted";
  } catch (const DeviceCapacityError& e) {
    EXPECT_NE(std::string(e.what()).find("'primary hits'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(context().memory.current, allocatedBefore) << "a refused render left buffers allocated";
  destroyGpuScene(context(), g);
}

// A scene too big for the device is refused before its BVH is built. The device is made smaller for the
// test (its limits are the context's): lavapipe's 2 GiB would need a 20M-triangle scene.
TEST_F(Limits, ASceneTooBigForTheDeviceIsRefusedBeforeItsBvh) {
  Scene scene = loadGltf(denseMesh(tempDir("limits-refused"), 200'000));  // 9.2 MiB of triangles
  DeviceInfo& info = context().info;
  const DeviceInfo saved = info;
  info.deviceLocalHeapBytes = context().memory.current + (8u << 20);
  try {
    uploadScene(context(), scene);
    ADD_FAILURE() << "a scene of 16 MiB was uploaded into 8 MiB";
  } catch (const DeviceCapacityError& e) {
    EXPECT_NE(std::string(e.what()).find("before their BVH, more than the"), std::string::npos) << e.what();
  }
  info = saved;
  info.maxBufferBytes = 4u << 20;
  try {
    uploadScene(context(), scene);
    ADD_FAILURE() << "10 MiB of triangles went into a 4 MiB buffer";
  } catch (const DeviceCapacityError& e) {
    EXPECT_NE(std::string(e.what()).find("'triangles' needs 10 MiB, more than the largest buffer"), std::string::npos)
        << e.what();
  }
  info = saved;
}

}  // namespace
}  // namespace manylight::test
