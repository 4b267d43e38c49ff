// Images every method must still render (tests/golden/*.exr, rendered with the arguments below at 32 x 32).
// Refactoring must not change what a method computes; a change that is meant to (a fix, a new estimator,
// new sample points) regenerates these files with `manylight render scenes/SCENE -o tests/golden/NAME.exr
// ARGS --width 32 --height 32` in the same commit, and says why there (the files' history is in git).
#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "render/image_compare.h"
#include "test_support.h"

namespace manylight::test {
namespace {

struct Golden {
  const char* name;
  const char* scene;
  const char* args;
  double maxRelMse;
  float maxDifference;
};

// Two tolerances. Rendering the same image twice: VPL light and compensation are summed with float
// atomics, whose order varies from run to run (relMSE about 1e-15, a few ulps per pixel); the path tracer
// is held to that. VPL images also carry the compact light record (LightRecord: 16-bit material,
// octahedral directions), which moves glossy VPL light by up to about 5e-4 of itself: measured against
// the full-precision record's images, relMSE 1.5e-12 on the Cornell box and 6.8e-10, max difference 3.8e-4, on the
// glossy corner-light scene with compensation. Those are held to relMSE 1e-8 and 1e-3, far below their
// Monte Carlo noise (the sweeps' relMSE against converged references is 1e-2 and more).
constexpr double kRerunRelMse = 1e-12;
constexpr float kRerunDifference = 1e-4f;
constexpr double kCompactLightRelMse = 1e-8;
constexpr float kCompactLightDifference = 1e-3f;

const Golden kGoldens[] = {
    {"cornell-pt", "cornell-box.gltf", "--method pt --spp 8", kRerunRelMse, kRerunDifference},
    {"cornell-vpl", "cornell-box.gltf", "--method vpl --lights 512 --visibility shadow-map", kCompactLightRelMse, kCompactLightDifference},
    {"corner-vpl-compensated", "corner-light.gltf", "--method vpl --lights 256 --compensate --visibility shadow-map", kCompactLightRelMse,
     kCompactLightDifference},
    {"cornell-vpl-hybrid", "cornell-box.gltf", "--method vpl --lights 256 --visibility hybrid", kCompactLightRelMse,
     kCompactLightDifference},
};

class Golden32 : public GpuTest {};

TEST_F(Golden32, EveryMethodStillRendersWhatItRenderedBefore) {
  for (const Golden& g : kGoldens) {
    Image before = readExr(std::string(MANYLIGHT_SOURCE_DIR) + "/tests/golden/" + g.name + ".exr");
    GpuScene scene = uploadScene(context(), loadGltf(scenePath(g.scene)));
    MethodRun run = runArgs(scene, g.args, 32, 32);
    destroyGpuScene(context(), scene);
    ASSERT_EQ(run.output.image.width, before.width) << g.name;
    ImageDifference d = compareImages(run.output.image, before);
    EXPECT_LT(d.relMse, g.maxRelMse) << g.name;
    float maxDifference = 0;
    for (size_t i = 0; i < before.pixels.size(); ++i)
      for (int c = 0; c < 3; ++c)
        maxDifference = std::max(maxDifference, std::abs(run.output.image.pixels[i][c] - before.pixels[i][c]));
    EXPECT_LT(maxDifference, g.maxDifference) << g.name;
  }
}

}  // namespace
}  // namespace manylight::test
