// --method auto and the specialised pipelines on the device: a diffuse scene is planned without
// a glossy pass, with pipelines that hold no glossy, anisotropic or texture code, whose image matches the
// general pipelines'; a glossy scene gets spherical lights; a small direct-lit scene the path tracer; every
// bundled scene renders under the plan.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene/gltf_loader.h"
#include "render/auto/candidates.h"
#include "render/image_compare.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

class AutoMethod : public GpuTest {};

struct Rendered {
  MethodRun run;
  std::vector<PipelineCompileRecord> compiles;  // the pipelines this render built (a library of its own)
  uint32_t sceneFeatureBits = 0;
};

Rendered renderWith(const std::string& path, const std::string& args, uint32_t width, uint32_t height,
                    int camera = -1) {
  SceneLoadOptions load;
  load.camera = camera;
  GpuScene gpuScene = uploadScene(context(), loadGltf(path, load));
  PipelineLibrary library(context());
  MethodRun run = runArgs(gpuScene, args, width, height, library);
  Rendered r{std::move(run), library.compileRecords(), sceneFeatureBits(gpuScene.features)};
  destroyGpuScene(context(), gpuScene);
  expectCleanRender(r.run.output);
  return r;
}

// The SPEC_SCENE_FEATURES every pipeline was built with (each pass that reads the scene has one).
std::set<uint32_t> featureVariants(const Rendered& r) {
  std::set<uint32_t> variants;
  for (const PipelineCompileRecord& c : r.compiles)
    for (const SpecConstant& s : c.constants)
      if (s.id == gpu::SPEC_SCENE_FEATURES) variants.insert(s.value);
  return variants;
}

// Every channel's mean within `tolerance` (relative) and the relative MSE below `relMse`.
void expectSameImage(const Image& a, const Image& b, double tolerance, double relMse) {
  ImageDifference d = compareImages(a, b);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.meanRatio[c], 1.0, tolerance) << "channel " << c;
  EXPECT_LT(d.relMse, relMse);
}

bool isSceneVariant(const std::set<uint32_t>& variants, uint32_t bits) { return variants == std::set<uint32_t>{bits}; }

TEST_F(AutoMethod, DiffuseScenePlansNoGlossyPassAndSpecialisedPipelinesThatMatchTheGeneralOnes) {
  const std::string options = " --lights 512 --pilot-lights 512 --seed 3";
  Rendered planned = renderWith(kCornell, "--method auto" + options, 48, 48);
  // Lambert only: no spherical lights. (The path tracer, which its pilot says converges here in the time
  // the VPLs would take, or clamped VPLs.)
  const std::string method = planned.run.settings["method"];
  EXPECT_TRUE(method == "pt" || method == "vpl") << method;
  ASSERT_FALSE(planned.run.output.methodStats["auto_plan"].empty());
  ASSERT_FALSE(planned.run.output.passes.empty());
  EXPECT_EQ(planned.run.output.passes.front().name, "auto_pilot");
  // One variant, the Cornell box's: triangle lights, no texture, anisotropy, specular lobe or punctual light.
  EXPECT_TRUE(isSceneVariant(featureVariants(planned), gpu::SCENE_FEATURE_TRIANGLE_LIGHTS));

  // Point lights asked for: the plan's render (one: it would average as many as its time fits) is the
  // render of the settings it prints, clamped VPLs or, where its check predicts less error for them,
  // compensated ones.
  Rendered points = renderWith(kCornell, "--method auto --light-model vpl --iterations 1" + options, 48, 48);
  EXPECT_EQ(points.run.settings["method"], "vpl");
  const std::string plan = points.run.settings["auto"]["plan"];
  Rendered replayed = renderWith(kCornell, plan, 48, 48);
  expectSameImage(points.run.output.image, replayed.run.output.image, 2e-3, 1e-4);
  // Plain clamped VPLs render the same with the general pipelines.
  Rendered specialised = renderWith(kCornell, "--method vpl" + options, 48, 48);
  Rendered general = renderWith(kCornell, "--method vpl --shader-variants general" + options, 48, 48);
  EXPECT_TRUE(isSceneVariant(featureVariants(general), gpu::SCENE_FEATURES_ALL));
  // The same light paths and gather: equal up to float rounding, which may flip a few roulette choices.
  expectSameImage(specialised.run.output.image, general.run.output.image, 2e-3, 1e-4);
}

// A textured, anisotropic metal and a Lambert floor under a point light: the variant keeps exactly the
// features used, and renders what the general pipelines render.
std::string texturedAnisotropicScene() {
  GltfBuilder b;
  std::vector<uint8_t> texels;
  for (int i = 0; i < 16; ++i) texels.insert(texels.end(), {uint8_t(40 + 12 * i), 200, uint8_t(250 - 10 * i), 255});
  nlohmann::json floor = lambertMaterial(glm::vec3(0.7f, 0.5f, 0.3f));
  floor["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", b.addTexture(4, 4, texels)}};
  nlohmann::json brushed = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.6, 0.4, 1}}, {"metallicFactor", 1.0},
                                                       {"roughnessFactor", 0.2}}},
                            {"extensions", {{"KHR_materials_anisotropy", {{"anisotropyStrength", 0.8}, {"anisotropyRotation", 0.6}}}}}};
  b.addMesh({{-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4}}, {0, 1, 2, 0, 2, 3}, b.addMaterial(floor));
  b.addMesh({{-1, 0, -2}, {-1, 2, -2}, {1, 2, -2}, {1, 0, -2}}, {0, 1, 2, 0, 2, 3}, b.addMaterial(brushed));
  b.addPointLight({0.5f, 1.5f, 1.0f}, {1, 1, 1}, 8.0f);
  b.setCamera({0, 1.2f, 3}, 0.9f);
  return b.write(tempDir("auto-textured") + "/textured.gltf");
}

TEST_F(AutoMethod, SpecialisedPipelinesKeepTheFeaturesUsedAndRenderAsTheGeneralOnes) {
  const std::string scene = texturedAnisotropicScene();
  for (const std::string method : {"pt --spp 4", "vpl --lights 256"}) {
    Rendered specialised = renderWith(scene, "--method " + method, 32, 24);
    Rendered general = renderWith(scene, "--method " + method + " --shader-variants general", 32, 24);
    EXPECT_EQ(specialised.sceneFeatureBits, gpu::SCENE_FEATURE_BASE_COLOR_TEXTURE | gpu::SCENE_FEATURE_ANISOTROPY |
                                                gpu::SCENE_FEATURE_SPECULAR_LOBE | gpu::SCENE_FEATURE_POINT_LIGHTS);
    EXPECT_TRUE(isSceneVariant(featureVariants(specialised), specialised.sceneFeatureBits)) << method;
    EXPECT_GT(imageMean(specialised.run.output.image), 0.0);
    expectSameImage(specialised.run.output.image, general.run.output.image, 2e-3, 1e-4);
  }
}

// A candidate's name without the visibility the plan gave every many-light candidate (its pilot's
// measure of the shadow maps decides it; the test is about the light models).
std::string withoutVisibility(const nlohmann::json& name) {
  std::string text = name.get<std::string>();
  const size_t at = text.find(" --visibility ");
  if (at == std::string::npos) return text;
  const size_t end = text.find(' ', at + 14);
  return text.substr(0, at) + (end == std::string::npos ? "" : text.substr(end));
}

// The analysis gives the kitchen spherical lights; the check then weighs them against the others.
TEST_F(AutoMethod, GlossySceneGetsSphericalLights) {
  Rendered kitchen = renderWith(scenePath("kitchen.gltf"), "--method auto --lights 256 --pilot-lights 1024", 24, 16);
  const nlohmann::json& candidates = kitchen.run.output.methodStats["auto_candidates"]["candidates"];
  ASSERT_EQ(candidates.size(), 4u) << candidates;
  EXPECT_EQ(withoutVisibility(candidates[0]["name"]), "--method vsl");
  EXPECT_EQ(withoutVisibility(candidates[1]["name"]), "--method vpl --compensate");
  EXPECT_EQ(withoutVisibility(candidates[2]["name"]), "--method vsl --near-mirrors gather --caustics vpls");  // its splash panel
  EXPECT_EQ(candidates[3]["name"].get<std::string>().rfind("--method pt --spp ", 0), 0u);
  size_t chosen = 0;
  for (size_t i = 0; i < candidates.size(); ++i) chosen += candidates[i]["chosen"].get<bool>() ? 1 : 0;
  EXPECT_EQ(chosen, 1u);
  // The user's light model wins over the plan's.
  Rendered points = renderWith(scenePath("kitchen.gltf"), "--method auto --lights 256 --pilot-lights 1024 --light-model vpl", 24, 16);
  EXPECT_EQ(points.run.settings["method"], "vpl");
}

TEST_F(AutoMethod, SmallDirectLitSceneGetsThePathTracer) {
  // A floor under a spot light and nothing else: every light path leaves the scene after its first hit.
  GltfBuilder b;
  b.addMesh({{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}}, {0, 1, 2, 0, 2, 3}, b.addMaterial(lambertMaterial(glm::vec3(0.6f, 0.3f, 0.2f))));
  b.addLight({{"type", "spot"}, {"intensity", 5.0}, {"spot", {{"outerConeAngle", 0.6}}}}, {0, 2, 0}, kLookDown);
  b.setCamera({0, 3, 3}, 0.8f, glm::vec4(-0.3826834f, 0, 0, 0.9238795f));
  Rendered floor = renderWith(b.write(tempDir("auto-direct") + "/floor.gltf"), "--method auto --spp 4 --pilot-lights 256", 16, 16);
  EXPECT_EQ(floor.run.settings["method"], "pt");
  EXPECT_EQ(floor.run.output.methodStats["auto_pilot"]["indirect_to_direct"], 0.0);
  EXPECT_GT(imageMean(floor.run.output.image, 0), imageMean(floor.run.output.image, 2));  // the floor's red
}

// Point lights clamped far too hard lose much of the indirect light (the Cornell box's camera 1, its
// light out of view): the check sees it in the image mean against compensated renders of the same
// lights, and the plan, whatever either's predicted error in the 2-s budget (it depends on the machine's
// speed: how many renders fit), runs the compensated ones, keeping the user's clamp (the analysis, told
// to compensate no loss, chose the clamped lights): a default loses no light.
TEST_F(AutoMethod, TheCheckSeesTheLightAClampLosesAndRunsTheCompensatedLights) {
  Rendered r = renderWith(scenePath("cornell-box.gltf"),
                          "--method auto --lights 1024 --pilot-lights 256 --light-model vpl --clamp 0.001 "
                          "--compensation-share 1 --time 2",
                          32, 32, /*camera=*/1);
  const nlohmann::json& table = r.run.output.methodStats["auto_candidates"]["candidates"];
  ASSERT_EQ(table.size(), 2u) << table;  // virtual lights asked for: no path tracer
  const nlohmann::json &clamped = table[0], &compensated = table[1];
  EXPECT_EQ(withoutVisibility(clamped["name"]), "--method vpl");
  EXPECT_EQ(withoutVisibility(compensated["name"]), "--method vpl --compensate");
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(clamped["mean_ratio"][c].get<double>(), 0.8) << c;  // measured 0.54 / 0.57 / 0.67
    EXPECT_NEAR(compensated["mean_ratio"][c].get<double>(), 1.0, 0.1) << c;
  }
  EXPECT_GT(clamped["bias_rel_mse"].get<double>(), 0.5 * clamped["predicted_rel_mse"].get<double>());
  EXPECT_EQ(compensated["bias_rel_mse"].get<double>(), 0.0);
  // An unbiased candidate's predicted error is its noise, at its allowance, averaged over the renders that fit.
  EXPECT_EQ(compensated["noise_allowance"].get<double>(), kLightSetNoiseAllowance);
  EXPECT_NEAR(compensated["predicted_rel_mse"].get<double>(),
              kLightSetNoiseAllowance * compensated["variance_rel_mse_one_render"].get<double>() /
                  compensated["renders"].get<int>(),
              1e-12);
  EXPECT_TRUE(compensated["chosen"].get<bool>()) << table;
  EXPECT_FALSE(clamped["chosen"].get<bool>()) << table;
  EXPECT_EQ(r.run.settings["method"], "vpl");
  EXPECT_EQ(r.run.settings["compensate"], true) << r.run.settings;
  EXPECT_NEAR(r.run.settings["clamp"].get<double>(), 0.001, 1e-6) << r.run.settings;
}

// Each channel's image mean over `seeds` renders of their own seeds (first seed `firstSeed`), with the
// standard error of that mean from the renders' spread.
struct MeanOverSeeds {
  glm::dvec3 mean{0}, standardError{0};
};
MeanOverSeeds channelMeansOverSeeds(const std::string& path, const std::string& args, uint32_t firstSeed,
                                    uint32_t seeds, uint32_t width, uint32_t height) {
  std::vector<glm::dvec3> means;
  for (uint32_t s = firstSeed; s < firstSeed + seeds; ++s) {
    const Image image = renderWith(path, args + " --seed " + std::to_string(s), width, height).run.output.image;
    means.push_back({imageMean(image, 0), imageMean(image, 1), imageMean(image, 2)});
  }
  MeanOverSeeds m;
  for (const glm::dvec3& x : means) m.mean += x / double(seeds);
  glm::dvec3 spread(0);
  for (const glm::dvec3& x : means) spread += (x - m.mean) * (x - m.mean) / double(seeds - 1);
  m.standardError = glm::sqrt(spread / double(seeds));
  return m;
}

// A default is a promise: whatever the plan picks at its own budget, every channel's image mean is the
// truth's within 1 % (the scenes whose many-light images were 6-7 % dark). Four seeds of the plan against
// four path-traced renders of other seeds (unbiased; 4096 spp at 16x12 give each channel's mean to about
// 0.1 %): the mean ratio may differ from 1 by 1 % and three of its standard errors, and that standard
// error must be small enough (0.5 %) for the test to see a 1 % loss. The coloured corner cannot be tested
// so at this size: the path tracer's 4096-spp renders' means spread by 1-3 % from seed to seed, and
// compensated VPLs (the plan's pick on some seeds) read 4-6 % above them in red and green, 0.3 % in blue;
// which is nearer the truth takes longer renders than a test has.
void expectThePlansChannelMeansAreTheTruths(const std::string& scene) {
  const uint32_t width = 16, height = 12, seeds = 4;
  const MeanOverSeeds truth = channelMeansOverSeeds(scenePath(scene), "--method pt --spp 4096", 101, seeds, width, height);
  const MeanOverSeeds plan = channelMeansOverSeeds(scenePath(scene), "--method auto", 1, seeds, width, height);
  for (int c = 0; c < 3; ++c) {
    const double ratio = plan.mean[c] / truth.mean[c];
    const double standardError = ratio * std::hypot(plan.standardError[c] / plan.mean[c],
                                                    truth.standardError[c] / truth.mean[c]);
    EXPECT_LT(standardError, 0.005) << "channel " << c;
    EXPECT_LE(std::abs(ratio - 1), 0.01 + 3 * standardError) << "channel " << c << ": ratio " << ratio;
  }
}

TEST_F(AutoMethod, ThePlansChannelMeansAreTheTruthsInTheConcertHall) {
  expectThePlansChannelMeansAreTheTruths("concert-hall.gltf");
}
TEST_F(AutoMethod, ThePlansChannelMeansAreTheTruthsInTheKitchen) {
  expectThePlansChannelMeansAreTheTruths("kitchen.gltf");
}

TEST_F(AutoMethod, EveryBundledSceneRendersUnderThePlan) {
  for (const auto& entry : std::filesystem::directory_iterator(std::string(MANYLIGHT_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() != ".gltf") continue;
    SCOPED_TRACE(entry.path().filename().string());
    Rendered r = renderWith(entry.path().string(), "--method auto --lights 128 --pilot-lights 256", 16, 12);
    // The camera inside the closed box sees no light, which shadow maps would leak in: the plan must not.
    if (entry.path().filename() == "closed-box.gltf") EXPECT_LT(imageMean(r.run.output.image), 1e-4);
    else EXPECT_GT(imageMean(r.run.output.image), 0.0);
    EXPECT_NE(r.run.settings["method"], "auto");
    EXPECT_GE(r.run.output.methodStats["auto_plan"].size(), 3u);  // shaders, light model, lights at least
  }
}

}  // namespace
}  // namespace manylight::test
