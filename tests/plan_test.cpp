// The automatic plan, without a device: the facts a scene is analysed into, on the bundled
// scenes, and the plan function on synthetic facts (with and without a pilot), one case per branch.
#include <gtest/gtest.h>

#include <cmath>

#include "render/auto/auto_plan.h"
#include "render/auto/candidates.h"
#include "render/image_compare.h"
#include "scene/gltf_loader.h"
#include "render/methods/run_method.h"
#include "test_support.h"

namespace manylight::test {
namespace {

bool hasDecision(const AutoPlan& plan, const std::string& topic, const std::string& choice) {
  for (const PlanDecision& d : plan.decisions)
    if (d.topic == topic && d.choice == choice) return !d.reason.empty();
  return false;
}

TEST(SceneFeatures, BundledScenesAreAnalysedAsTheirScriptsBuildThem) {
  SceneFeatures cornell = analyseScene(loadGltf(scenePath("cornell-box.gltf")));
  EXPECT_EQ(cornell.materials, cornell.lambert);
  EXPECT_EQ(cornell.glossy + cornell.metallic + cornell.anisotropic + cornell.textured, 0u);
  EXPECT_EQ(cornell.emissive, 1u);
  EXPECT_EQ(cornell.emissiveTriangles, 2u);  // the ceiling light's quad
  EXPECT_EQ(cornell.pointLights + cornell.spotLights + cornell.directionalLights, 0u);

  SceneFeatures kitchen = analyseScene(loadGltf(scenePath("kitchen.gltf")));  // tools/make_kitchen.py
  EXPECT_EQ(kitchen.materials, 10u);
  EXPECT_EQ(kitchen.anisotropic, 2u);  // the counter tops, two brushing directions
  EXPECT_EQ(kitchen.nearMirror, 1u);   // the splash panel
  EXPECT_EQ(kitchen.metallic, 5u);     // two brushed steels, mirror steel, copper, polished steel
  EXPECT_EQ(kitchen.spotLights, 1u);
  EXPECT_EQ(kitchen.emissiveTriangles, 0u);

  SceneFeatures hall = analyseScene(loadGltf(scenePath("concert-hall.gltf")));
  EXPECT_EQ(hall.metallic, 1u);  // the brass walls
  EXPECT_EQ(hall.glossy, 2u);    // the brass (roughness 0.3) and the varnished stage (0.2)
  EXPECT_EQ(hall.scale, 8.0f);   // 8 m wide, 5 m tall: the largest extent, rounded up to a power of two
}

// Caustic casters (scene_types.h's CAUSTIC_MAX_ALPHA: a specular lobe narrower than roughness 0.2) and
// their bounds, from which trace_caustics aims its particles: the corner-light scene's near-mirror box
// (roughness 0.05; 12 triangles, 0.9 tall, 0.9 x 0.9 turned by 25 degrees), not its glossy panel (0.25);
// none in the Lambertian Cornell box.
TEST(SceneFeatures, CausticCastersAreTheNearMirrorsAndTheirBoundsHoldThem) {
  SceneFeatures corner = analyseScene(loadGltf(scenePath("corner-light.gltf")));  // tools/make_corner_light.py
  EXPECT_EQ(corner.causticCasterTriangles, 12u);
  const glm::vec3 extent = corner.casterBoundsMax - corner.casterBoundsMin;
  const float turned = 0.9f * (std::cos(glm::radians(25.0f)) + std::sin(glm::radians(25.0f)));
  EXPECT_NEAR(extent.y, 0.9f, 1e-5f);
  EXPECT_NEAR(extent.x, turned, 1e-5f);
  EXPECT_NEAR(extent.z, turned, 1e-5f);
  EXPECT_EQ(analyseScene(loadGltf(scenePath("cornell-box.gltf"))).causticCasterTriangles, 0u);

  gpu::Material m = defaultMaterial();  // metallic 1
  m.roughness = 0.19f;
  EXPECT_TRUE(mayCastCaustics(m));
  m.roughness = 0.21f;
  EXPECT_FALSE(mayCastCaustics(m));
  m.roughness = 0.0f;
  m.metallic = 0.0f;
  m.specularFactor = 0.0f;  // pure Lambert: no lobe to cast with, however smooth
  EXPECT_FALSE(mayCastCaustics(m));
}

RenderSettings lights(uint32_t count) {
  RenderSettings request;
  request.manyLight.lights.count = count;
  return request;
}

// The plan's settings as a command line (the options that differ from its method's preset).
std::string argsOf(const AutoPlan& plan) { return formatRenderArguments(plan.settings); }
Method methodOf(const AutoPlan& plan) { return plan.settings.method; }

TEST(AutoPlan, WithoutAPilotTheSceneFileDecides) {
  const PilotFacts none;
  SceneFeatures diffuse;
  diffuse.materials = diffuse.lambert = 3;
  diffuse.pointLights = 1;
  diffuse.triangles = 100;
  AutoPlan plain = planRender(diffuse, none, lights(4096));
  EXPECT_EQ(argsOf(plain), "--method vpl");
  EXPECT_EQ(methodOf(plain), Method::Vpl);
  EXPECT_TRUE(plain.clampedPointLights);
  EXPECT_TRUE(hasDecision(plain, "light model", "point lights, clamped"));
  EXPECT_TRUE(hasDecision(plain, "compensation", "none"));  // not measured
  EXPECT_TRUE(hasDecision(plain, "shaders", "specialised to point lights"));

  SceneFeatures glossy = diffuse;
  glossy.glossy = glossy.metallic = glossy.specularLobe = 1;
  glossy.textures = glossy.textured = 1;
  glossy.textureSlots = gpu::SCENE_FEATURE_BASE_COLOR_TEXTURE;
  AutoPlan spheres = planRender(glossy, none, lights(4096));
  EXPECT_EQ(argsOf(spheres), "--method vsl");
  EXPECT_FALSE(spheres.clampedPointLights);
  EXPECT_TRUE(hasDecision(spheres, "emission", "whole BRDF lobe"));
  EXPECT_TRUE(hasDecision(spheres, "shaders", "specialised to base colour textures, specular lobe, point lights"));

  SceneFeatures brushed = diffuse;  // anisotropic alone counts when nothing was measured
  brushed.anisotropic = 1;
  EXPECT_EQ(argsOf(planRender(brushed, none, lights(4096))), "--method vsl");

  AutoPlan many = planRender(glossy, none, lights(100000));
  EXPECT_EQ(argsOf(many), "--method mrcs --lights 100000 --light-model vsl");
  EXPECT_TRUE(hasDecision(many, "lights", "row-column sampling"));
  EXPECT_FALSE(hasDecision(many, "warning", "near-mirror receivers"));
  glossy.nearMirror = 1;
  EXPECT_TRUE(hasDecision(planRender(glossy, none, lights(100000)), "warning", "near-mirror receivers"));
  EXPECT_EQ(argsOf(planRender(diffuse, none, lights(kRowColumnLights))), "--method mrcs --lights 32768");

  SceneFeatures dark;
  dark.materials = dark.lambert = 1;
  EXPECT_EQ(argsOf(planRender(dark, none, lights(4096))), "--method pt");

  // Every plan's settings are its method's own: no option of another method.
  for (const AutoPlan& p : {plain, spheres, many})
    EXPECT_TRUE(planMethod(parseRenderSettings(argsOf(p)), diffuse).unused.empty()) << argsOf(p);
  EXPECT_FALSE(describeAutoPlan(spheres, spheres.settings, {}).empty());
}

// Facts of a pilot over a scene with glossy materials: what it measured decides.
PilotFacts measured(double glossyIndirect, double glossyLit, double indirectToDirect, double clampRemoved,
                    double glossyPixels = 0.5) {
  PilotFacts pilot;
  pilot.paths.glossyPixelShare = glossyPixels;
  pilot.ran = true;
  pilot.paths.vertices = 2048;
  pilot.paths.glossyIndirectShare = glossyIndirect;
  pilot.paths.glossyLitShare = glossyLit;
  pilot.paths.indirectToDirect = indirectToDirect;
  pilot.clampRemovedShare = clampRemoved;
  pilot.clamp = 10;
  return pilot;
}

// Two Lambert and two glossy materials over 2^20 triangles (not small), lit by a spot light.
SceneFeatures glossySpotScene() {
  SceneFeatures f;
  f.materials = 4;
  f.lambert = 2;
  f.glossy = f.specularLobe = 2;
  f.spotLights = 1;
  f.triangles = 1u << 20;
  return f;
}

TEST(AutoPlan, ThePilotDecidesTheLightModelCompensationAndThePathTracer) {
  const SceneFeatures f = glossySpotScene();

  // Glossy materials that receive almost no light: point lights; clamping removes little: no compensation.
  AutoPlan dim = planRender(f, measured(0.001, 0.01, 0.6, 0.02), lights(4096));
  EXPECT_EQ(argsOf(dim), "--method vpl");
  EXPECT_TRUE(hasDecision(dim, "compensation", "none"));
  // ... removes much: compensation.
  AutoPlan lossy = planRender(f, measured(0.001, 0.01, 0.6, 0.2), lights(4096));
  EXPECT_EQ(argsOf(lossy), "--method vpl --compensate");
  EXPECT_TRUE(hasDecision(lossy, "compensation", "on"));
  RenderSettings strict = lights(4096);
  strict.autoPlan.compensationShare = 0.5;
  EXPECT_EQ(argsOf(planRender(f, measured(0.001, 0.01, 0.6, 0.2), strict)), "--method vpl --compensation-share 0.5");
  // Lit glossy surfaces the camera hardly sees, which hold little light: point lights.
  EXPECT_EQ(methodOf(planRender(f, measured(0.3, 0.01, 0.6, 0.0, 0.01), lights(4096))), Method::Vpl);
  // Glossy surfaces in view lit indirectly, or holding light they would emit as glossy VPLs (seen or
  // not): spherical lights, which are not clamped (no compensation decision).
  for (const PilotFacts& glossy : {measured(0.01, 0.01, 0.6, 0.2), measured(0.0, 0.3, 0.6, 0.2, 0.0)}) {
    AutoPlan plan = planRender(f, glossy, lights(4096));
    EXPECT_EQ(argsOf(plan), "--method vsl");
    EXPECT_TRUE(hasDecision(plan, "light model", "spherical lights"));
    EXPECT_FALSE(hasDecision(plan, "compensation", "on"));
  }
  // A small scene where a bounce keeps little light: the path tracer; a large one keeps its VPLs.
  SceneFeatures small = f;
  small.triangles = 12;
  EXPECT_EQ(argsOf(planRender(small, measured(0.0, 0.0, 0.01, 0.0), lights(4096))), "--method pt");
  EXPECT_EQ(methodOf(planRender(f, measured(0.0, 0.0, 0.01, 0.0), lights(4096))), Method::Vpl);
  // Where the pilot measured the path tracer, it renders the samples that fit the budget, not the
  // preset's (a directly lit panel rendered 64 spp in a time that held 192); the user's --spp wins.
  PilotFacts withCandidates = measured(0.0, 0.0, 0.01, 0.0);
  CandidateEstimate pt;
  pt.name = "--method pt --spp 300";
  pt.settings.method = Method::PathTracer;
  pt.settings.frame.samplesPerPixel = 300;
  pt.unbiased = true;
  pt.renderMs = 3000;
  pt.varianceRelMse = 0.002;
  withCandidates.candidates = {pt};
  withCandidates.candidateBudget = 3000;
  const AutoPlan budgeted = planRender(small, withCandidates, lights(4096));
  EXPECT_EQ(argsOf(budgeted), "--method pt --spp 300");
  EXPECT_TRUE(hasDecision(budgeted, "samples", "300 spp"));
  RenderSettings fewer = lights(4096);
  fewer.frame.samplesPerPixel = 8;
  fewer.given.insert("--spp");
  EXPECT_EQ(argsOf(planRender(small, withCandidates, fewer)), "--method pt --spp 8");
  // Light paths that hit nothing: the path tracer.
  PilotFacts empty = measured(0, 0, 0, -1);
  empty.paths.vertices = 0;
  EXPECT_TRUE(hasDecision(planRender(f, empty, lights(4096)), "method", "path tracer"));
}

// Two Lambert materials over `triangles` triangles, lit by an area light of two triangles.
SceneFeatures lambertRoom(uint64_t triangles) {
  SceneFeatures f;
  f.materials = f.lambert = 2;
  f.emissiveTriangles = 2;
  f.triangles = triangles;
  return f;
}

TEST(AutoPlan, ThePathTracerWhereItsPilotPredictsASmallErrorAtTheVirtualLightsTime) {
  const SceneFeatures f = lambertRoom(1u << 20);
  PilotFacts pilot = measured(0.0, 0.0, 0.6, 0.0);
  pilot.cost = {1e-6, 1e-7, 1e-4};  // ms per light texel, per pair, per pixel
  pilot.pathTracer.msPerPixelSample = 1e-4;
  RenderSettings request = lights(4096);
  request.frame.width = request.frame.height = 100;
  // 4096 x 1024 texels x 1e-6 + 4096 x 1e4 pairs x 1e-7 + 1e4 x 1e-4 ms = 4.2 + 4.1 + 1 = 9.3 ms: 9.3 spp.
  pilot.pathTracer.relMsePerSample = 0.05;  // 0.0054 at 9.3 spp
  AutoPlan easy = planRender(f, pilot, request);
  EXPECT_EQ(argsOf(easy), "--method pt --width 100 --height 100 --spp 9");
  EXPECT_TRUE(hasDecision(easy, "method", "path tracer, 9 spp"));
  pilot.pathTracer.relMsePerSample = 0.5;  // 0.054
  EXPECT_EQ(argsOf(planRender(f, pilot, request)), "--method vpl --width 100 --height 100");
  pilot.pathTracer.relMsePerSample = 0.05;
  request.given.insert("--light-model");  // virtual lights asked for
  EXPECT_EQ(methodOf(planRender(f, pilot, request)), Method::Vpl);
}

TEST(AutoPlan, VisibilityFollowsWhatTheShadowMapsGetWrong) {
  const SceneFeatures f = lambertRoom(1u << 20);
  PilotFacts pilot = measured(0.0, 0.0, 0.6, 0.0);
  // Shadow rays are the default: a plan that keeps them prints nothing for them.
  for (auto [share, args] : {std::pair{0.005, " --visibility shadow-map"}, std::pair{0.015, " --visibility hybrid"},
                             std::pair{0.1, " --visibility hybrid"}, std::pair{0.9, ""}}) {
    pilot.shadowMapErrorShare = share;
    EXPECT_EQ(argsOf(planRender(f, pilot, lights(4096))), std::string("--method vpl") + args) << share;
  }
  RenderSettings given = lights(4096);
  given.given.insert("--visibility");
  EXPECT_EQ(argsOf(planRender(f, pilot, given)), "--method vpl");
}

TEST(AutoPlan, WhatTheUserGivesOverridesTheDecision) {
  const SceneFeatures f = lambertRoom(100);
  const PilotFacts lossy = measured(0.0, 0.0, 0.6, 0.2);
  RenderSettings request = parseRenderSettings("--light-model vsl");
  AutoPlan spheres = planRender(f, lossy, request);
  EXPECT_EQ(argsOf(spheres), "--method vsl");
  EXPECT_TRUE(hasDecision(spheres, "light model", "spherical lights"));
  AutoPlan unclamped = planRender(f, lossy, parseRenderSettings("--clamp off"));
  EXPECT_EQ(argsOf(unclamped), "--method vpl --clamp off");
  EXPECT_FALSE(unclamped.clampedPointLights);
  EXPECT_EQ(argsOf(planRender(f, measured(0.0, 0.0, 0.6, 0.0), parseRenderSettings("--compensate"))),
            "--method vpl --compensate");
}

// What the user gives wins over the plan field by field, and what is printed is what runs: a path tracer
// planned at its own spp renders the user's --spp 4, says the plan's was overridden, and its "render
// options" line holds --spp 4 (before, the plan printed "--method pt --spp 946" and rendered 4 spp). The
// user's --lights, --clamp and --visibility stand the same way; an option the planned method does not
// read is named once.
TEST(AutoPlan, TheUsersOptionsOverrideThePlanAndThePrintedPlanIsWhatRuns) {
  const SceneFeatures f = lambertRoom(1u << 20);
  PilotFacts pilot = measured(0.0, 0.0, 0.6, 0.0);
  pilot.cost = {1e-6, 1e-7, 1e-4};
  pilot.pathTracer.msPerPixelSample = 1e-4;
  pilot.pathTracer.relMsePerSample = 0.05;
  auto printed = [&](const AutoPlan& plan) {
    const MethodPlan running = planMethod(plan.settings, f);
    return describeAutoPlan(plan, running.settings, running.read);
  };
  const AutoPlan fewSamples = planRender(f, pilot, parseRenderSettings("--width 100 --height 100 --spp 4 --lights 2000"));
  ASSERT_EQ(fewSamples.settings.method, Method::PathTracer);
  EXPECT_EQ(fewSamples.settings.frame.samplesPerPixel, 4u);
  const std::string text = printed(fewSamples);
  EXPECT_NE(text.find("overridden: --spp 4 is yours (the plan's: "), std::string::npos) << text;
  EXPECT_NE(text.find("render options: --method pt --width 100 --height 100 --spp 4\n"), std::string::npos) << text;
  const MethodPlan ran = planMethod(fewSamples.settings, f);
  GroupsRead read = ran.read;
  read.insert(AutoPlanSettings::kGroup);
  const std::vector<std::string> unused = unusedOptionWarnings(fewSamples.settings, read, "--method pt");
  ASSERT_EQ(unused.size(), 1u);
  EXPECT_NE(unused[0].find("--lights does not apply to --method pt"), std::string::npos) << unused[0];

  pilot.pathTracer.relMsePerSample = 5;  // the path tracer would not converge: virtual lights
  const AutoPlan given = planRender(f, pilot, parseRenderSettings("--lights 3000 --clamp 0.5 --visibility ray"));
  EXPECT_EQ(given.settings.method, Method::Vpl);
  EXPECT_EQ(given.settings.manyLight.lights.count, 3000u);
  EXPECT_EQ(given.settings.manyLight.clamp.clamp, (Clamp{ClampMode::Fixed, 0.5f}));
  EXPECT_EQ(given.settings.manyLight.visibility.mode, VplVisibility::Ray);
  EXPECT_NE(printed(given).find("render options: --method vpl --spp 1 --lights 3000 --clamp 0.5\n"), std::string::npos)
      << printed(given);
}

// An image of `value` in every channel, each pixel times (1 + noise * u), u uniform in [-1, 1].
Image noisyImage(uint32_t side, glm::vec3 value, double noise, uint32_t seed) {
  Image image = blackImage(side, side);
  uint32_t state = seed * 747796405u + 2891336453u;
  for (glm::vec4& p : image.pixels) {
    state = state * 747796405u + 2891336453u;
    const float u = float(state >> 8) / float(1u << 24) * 2 - 1;
    p = glm::vec4(value * float(1 + noise * u), 1);
  }
  return image;
}

TEST(Candidates, TheBiasIsTheMeanRatioBeyondWhatTheNoiseExplains) {
  const glm::vec3 truth(0.5f, 0.25f, 1.0f);
  const Image u0 = noisyImage(64, truth, 0.3, 1), u1 = noisyImage(64, truth, 0.3, 2);
  // 10 % too dark in red only.
  CandidateEstimate dark;
  estimateBias(dark, noisyImage(64, truth * glm::vec3(0.9f, 1, 1), 0.1, 3),
               noisyImage(64, truth * glm::vec3(0.9f, 1, 1), 0.1, 4), u0, u1);
  EXPECT_NEAR(dark.meanRatio[0], 0.9, 0.01);
  EXPECT_NEAR(dark.meanRatio[1], 1.0, 0.01);
  EXPECT_NEAR(dark.meanRatio[2], 1.0, 0.01);
  EXPECT_LT(dark.meanRatioError[0], 0.01);
  // (0.1^2 - se^2) x 0.5^2 / (0.5^2 + 0.01), over three channels.
  EXPECT_NEAR(dark.biasRelMse, 0.01 * 0.25 / 0.26 / 3, 0.0005);
  // The same light: no bias beyond the noise.
  CandidateEstimate same;
  estimateBias(same, noisyImage(64, truth, 0.1, 5), noisyImage(64, truth, 0.1, 6), u0, u1);
  EXPECT_LT(same.biasRelMse, 1e-5);
  // An unbiased candidate has no bias whatever its ratio says.
  CandidateEstimate unbiased;
  unbiased.unbiased = true;
  estimateBias(unbiased, noisyImage(64, truth * 0.9f, 0.1, 3), noisyImage(64, truth * 0.9f, 0.1, 4), u0, u1);
  EXPECT_NEAR(unbiased.meanRatio[0], 0.9, 0.01);
  EXPECT_EQ(unbiased.biasRelMse, 0.0);
  // Two renders that differ: their noise, per render, from their difference.
  EXPECT_GT(oneRenderRelMse(u0, u1), 0.01);
  EXPECT_EQ(oneRenderRelMse(u0, u0), 0.0);
  // The mean's standard error: none for one image twice, about noise / sqrt(3 pixels) a channel otherwise.
  EXPECT_EQ(relativeMeanError(u0, u0), 0.0);
  EXPECT_GT(relativeMeanError(u0, u1), 0.0);
  EXPECT_LT(relativeMeanError(u0, u1), 3 * 0.05);
}

// One render's noise from several renders: their sample variance per pixel, relative to the scale (the
// uniform noise of +-n has variance n^2 / 3); a spike in one of them counts against the scale it is
// measured against, not against the mean it lifts.
TEST(Candidates, OneRendersNoiseIsItsRendersSampleVarianceAgainstTheScale) {
  const glm::vec3 truth(0.5f, 0.25f, 1.0f);
  Image scale = blackImage(64, 64);
  for (glm::vec4& p : scale.pixels) p = glm::vec4(truth, 1);
  std::vector<Image> renders;
  for (uint32_t seed = 1; seed <= 4; ++seed) renders.push_back(noisyImage(64, truth, 0.3, seed));
  const std::vector<const Image*> four = {&renders[0], &renders[1], &renders[2], &renders[3]};
  double expected = 0;
  for (int c = 0; c < 3; ++c) expected += 0.09 / 3 * truth[c] * truth[c] / (truth[c] * truth[c] + kRelMseEpsilon) / 3;
  EXPECT_NEAR(oneRenderRelMse(four, scale), expected, 0.1 * expected);
  EXPECT_NEAR(oneRenderRelMse({four[0], four[1]}, scale), expected, 0.15 * expected);
  EXPECT_EQ(oneRenderRelMse({four[0], four[0]}, scale), 0.0);
  EXPECT_THROW(oneRenderRelMse({four[0]}, scale), std::logic_error);
  // One pixel 100x its value in one render of four: a sample variance of (99 v)^2 / 4 there.
  renders[2].pixels[7] *= 100.0f;
  double spike = 0;
  for (int c = 0; c < 3; ++c) spike += 99.0 * 99.0 * truth[c] * truth[c] / 4 / (truth[c] * truth[c] + kRelMseEpsilon);
  spike /= 64 * 64 * 3;
  EXPECT_GT(oneRenderRelMse(four, scale), expected + 0.9 * spike);
}

// Renders whose light set swings each image's whole light (x0.8, x1.25: the concert hall's light sets
// swing its mean by 20 %) hide a 5 % loss from the ratio of independent means; paired with the unbiased
// renders of the same light sets, the loss is seen, its error the pairs' disagreement.
TEST(Candidates, APairedUnbiasedRenderOfTheSameLightSetSeesTheBiasTheSwingHides) {
  const glm::vec3 truth(0.5f, 0.25f, 1.0f);
  const Image u0 = noisyImage(64, truth * 0.8f, 0.05, 1), u1 = noisyImage(64, truth * 1.25f, 0.05, 2);
  const Image a = noisyImage(64, truth * 0.8f * 0.95f, 0.05, 3), b = noisyImage(64, truth * 1.25f * 0.95f, 0.05, 4);
  CandidateEstimate independent, paired;
  estimateBias(independent, a, b, u0, u1);
  estimatePairedBias(paired, a, b, u0, u1, meanImage(u0, u1));
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(independent.meanRatioError[c], 0.1) << c;  // the swing: the 5 % is within the noise
    EXPECT_NEAR(paired.meanRatio[c], 0.95, 0.005) << c;
    EXPECT_LT(paired.meanRatioError[c], 0.005) << c;
  }
  EXPECT_LT(independent.biasRelMse, 1e-4);
  // 0.05^2 less the error's square, x v^2 / (v^2 + epsilon) averaged over the three channels.
  EXPECT_GT(paired.biasRelMse, 0.8 * 0.0025 * 0.9);
  EXPECT_LT(paired.biasRelMse, 0.0025);
  // Pairs that disagree as much as the loss: not counted as bias.
  CandidateEstimate disagreeing;
  estimatePairedBias(disagreeing, a, noisyImage(64, truth * 1.25f * 1.05f, 0.05, 4), u0, u1, meanImage(u0, u1));
  EXPECT_LT(disagreeing.biasRelMse, 1e-4);
}

// A bias that moves light within the image (10 % from the right half to the left: the mean unchanged)
// is seen pixel by pixel against the paired unbiased renders, not by the mean ratio.
TEST(Candidates, APairedRenderSeesABiasThatMovesLightWithinTheImage) {
  const glm::vec3 truth(0.5f, 0.5f, 0.5f);
  const Image u0 = noisyImage(64, truth * 0.8f, 0.05, 1), u1 = noisyImage(64, truth * 1.25f, 0.05, 2);
  auto moved = [](Image image) {
    for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] *= glm::vec4(glm::vec3(i % 64 < 32 ? 1.1f : 0.9f), 1);
    return image;
  };
  CandidateEstimate blurred;
  estimatePairedBias(blurred, moved(noisyImage(64, truth * 0.8f, 0.05, 1)), moved(noisyImage(64, truth * 1.25f, 0.05, 2)),
                     u0, u1, meanImage(u0, u1));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(blurred.meanRatio[c], 1.0, 0.002) << c;
  // Per pixel 10 % off: about 0.1^2 of the squared value (~0.96 of it past the epsilon), the noise taken out.
  EXPECT_GT(blurred.biasRelMse, 0.007);
  EXPECT_LT(blurred.biasRelMse, 0.013);
  CandidateEstimate same;
  estimatePairedBias(same, noisyImage(64, truth * 0.8f, 0.05, 3), noisyImage(64, truth * 1.25f, 0.05, 4), u0, u1,
                     meanImage(u0, u1));
  EXPECT_LT(same.biasRelMse, 5e-4);
}

TEST(Candidates, TheLeastPredictedErrorInTheBudgetWins) {
  CandidateEstimate biased, unbiased, slow;
  biased.renderMs = 1000;
  biased.varianceRelMse = 0.01;
  biased.biasRelMse = 0.02;  // predicted 0.03
  unbiased.renderMs = 1000;
  unbiased.varianceRelMse = 0.025;  // predicted 0.025
  slow.renderMs = 4000;
  slow.varianceRelMse = 0.001;
  EXPECT_EQ(chooseCandidate({biased, unbiased}, 1000), 1u);
  // A longer budget averages renders: the unbiased one's noise falls, the bias does not.
  EXPECT_EQ(rendersInBudget(unbiased, 3500), 3u);
  EXPECT_NEAR(predictedRelMse(unbiased, 3500), 0.025 / 3, 1e-12);
  EXPECT_NEAR(predictedRelMse(biased, 3500), 0.02 + 0.01 / 3, 1e-12);
  // A render longer than the budget runs once, and takes its own time.
  EXPECT_EQ(rendersInBudget(slow, 1000), 1u);
  EXPECT_EQ(predictedMs(slow, 1000), 4000.0);
  EXPECT_EQ(chooseCandidate({biased, unbiased, slow}, 1000), 2u);
  // Equal errors: the faster.
  CandidateEstimate fast = unbiased;
  fast.renderMs = 500;
  EXPECT_EQ(chooseCandidate({unbiased, fast}, 500), 1u);
  const std::string table = describeCandidates({biased, unbiased}, 1000, 1);
  EXPECT_NE(table.find("* "), std::string::npos) << table;
  EXPECT_NE(table.find("bias 67 %"), std::string::npos) << table;  // 0.02 of 0.03
}

// A many-light candidate's noise, from a few draws of its light set, is counted at its allowance: it
// displaces a path tracer of the same time only where what its pilot shows is less than that one's over
// the allowance, and the table says so.
TEST(Candidates, AManyLightCandidatesNoiseIsCountedAtItsAllowance) {
  CandidateEstimate lights, pt;
  lights.renderMs = pt.renderMs = 1000;
  lights.unbiased = pt.unbiased = true;
  lights.noiseAllowance = kLightSetNoiseAllowance;
  pt.varianceRelMse = 0.01;
  lights.varianceRelMse = 0.8 * pt.varianceRelMse / kLightSetNoiseAllowance;  // shown less than the path tracer's
  EXPECT_NEAR(predictedRelMse(lights, 3000), 0.8 * 0.01 / 3, 1e-12);
  EXPECT_EQ(chooseCandidate({lights, pt}, 3000), 0u);
  lights.varianceRelMse = 1.2 * pt.varianceRelMse / kLightSetNoiseAllowance;  // shown less, counted more
  EXPECT_EQ(chooseCandidate({lights, pt}, 3000), 1u);
  // To a target, the renders it needs count the allowance too.
  EXPECT_EQ(rendersInBudget(lights, CandidateBudget(0, 0.0007)), 18u);  // 0.006 x 2 / 0.0007 = 17.1
  const std::string table = describeCandidates({lights, pt}, 3000, 1);
  EXPECT_NE(table.find("its pilot's noise x2"), std::string::npos) << table;
}

// A darker image of less noise would win on relMSE alone; a default loses no light, so a biased candidate
// whose pilot does not show its mean within the bound is left out, and one that does is taken.
TEST(Candidates, ABiasedCandidateWhoseMeanIsNotShownWithinTheBoundIsLeftOut) {
  CandidateEstimate darker, unbiased;
  darker.renderMs = unbiased.renderMs = 1000;
  darker.varianceRelMse = 0.001;
  darker.biasRelMse = 0.0025;  // predicted 0.0035, against the unbiased 0.01
  darker.meanRatio = {0.95, 0.95, 0.95};
  darker.meanRatioError = {0.005, 0.005, 0.005};
  unbiased.unbiased = true;
  unbiased.varianceRelMse = 0.01;
  EXPECT_FALSE(meanWithinBound(darker));
  EXPECT_TRUE(meanWithinBound(unbiased));
  EXPECT_EQ(chooseCandidate({darker, unbiased}, 1000), 1u);
  EXPECT_NE(describeCandidates({darker, unbiased}, 1000, 1).find("left out"), std::string::npos);
  // Within 1 % by two standard errors in every channel: taken; one channel out, or too uncertain: not.
  CandidateEstimate close = darker;
  close.meanRatio = {0.995, 0.996, 0.997};
  close.meanRatioError = {0.002, 0.002, 0.001};
  EXPECT_TRUE(meanWithinBound(close));
  EXPECT_EQ(chooseCandidate({close, unbiased}, 1000), 0u);
  CandidateEstimate oneChannel = close;
  oneChannel.meanRatio[2] = 1.02;
  EXPECT_FALSE(meanWithinBound(oneChannel));
  CandidateEstimate uncertain = close;
  uncertain.meanRatioError = {0.01, 0.01, 0.01};
  EXPECT_FALSE(meanWithinBound(uncertain));
  // Where no candidate is within the bound, the least error of all, none said to be left out.
  EXPECT_EQ(chooseCandidate({darker, oneChannel}, 1000), 0u);
  EXPECT_EQ(describeCandidates({darker, oneChannel}, 1000, 0).find("left out"), std::string::npos);
}

// Candidates beside spherical lights of `spheres`: compensated point lights of the same settings, and
// the path tracer at `spp`, each unbiased, with its time and one render's noise.
CandidateEstimate compensatedPointsBeside(const RenderSettings& spheres, double renderMs, double varianceRelMse) {
  CandidateEstimate c;
  c.name = "--method vpl --compensate";
  c.settings = spheres;
  c.settings.method = Method::Vpl;
  c.settings.manyLight.model.model = LightModel::Points;
  c.settings.manyLight.compensation.enabled = true;
  c.unbiased = true;
  c.renderMs = renderMs;
  c.varianceRelMse = varianceRelMse;
  return c;
}

CandidateEstimate pathTracerBeside(const RenderSettings& spheres, uint32_t spp, double renderMs, double varianceRelMse) {
  CandidateEstimate c;
  c.name = "--method pt --spp " + std::to_string(spp);
  c.settings = spheres;
  c.settings.method = Method::PathTracer;
  c.settings.frame.samplesPerPixel = spp;
  c.unbiased = true;
  c.renderMs = renderMs;
  c.varianceRelMse = varianceRelMse;
  return c;
}

TEST(AutoPlan, TheCheckedCandidatesDecideTheMethodAndTheTableIsPrinted) {
  const SceneFeatures f = glossySpotScene();
  PilotFacts pilot = measured(0.01, 0.01, 0.6, 0.2);  // glossy: spherical lights, as the analysis goes
  RenderSettings user = lights(4096);
  CandidateEstimate vsl;
  vsl.name = "--method vsl";
  vsl.settings = planRender(f, pilot, user).settings;
  vsl.renderMs = 1000;
  vsl.varianceRelMse = 0.01;
  vsl.biasRelMse = 0.05;
  vsl.meanRatio = {0.9, 0.91, 0.92};
  vsl.meanRatioError = {0.001, 0.002, 0.003};
  vsl.meanRatioOf = "--method vpl --compensate's renders of the same lights";
  const CandidateEstimate compensated = compensatedPointsBeside(vsl.settings, 1200, 0.02);
  const CandidateEstimate pt = pathTracerBeside(vsl.settings, 40, 1000, 0.1);
  pilot.candidates = {vsl, compensated, pt};
  pilot.candidateBudget = 1000;
  AutoPlan plan = planRender(f, pilot, user);
  EXPECT_EQ(argsOf(plan), "--method vpl --compensate");
  EXPECT_TRUE(hasDecision(plan, "method", "--method vpl --compensate"));
  EXPECT_EQ(plan.chosenCandidate, 1u);
  GroupsRead read;
  const std::string printed = describeAutoPlan(plan, plan.settings, read);
  EXPECT_NE(printed.find("candidates"), std::string::npos) << printed;
  EXPECT_NE(printed.find("* --method vpl --compensate"), std::string::npos) << printed;
  // Each mean ratio names what it is of; the candidate the others are measured against says so.
  EXPECT_NE(printed.find("mean 0.900 / 0.910 / 0.920 (+-0.003) of --method vpl --compensate's renders of the same lights"),
            std::string::npos) << printed;
  EXPECT_NE(printed.find("the means' reference"), std::string::npos) << printed;
  // The path tracer where its error is least; the user's --spp still wins over the plan's.
  pilot.candidates[2].varianceRelMse = 0.001;
  EXPECT_EQ(argsOf(planRender(f, pilot, user)), "--method pt --spp 40");
  user.frame.samplesPerPixel = 8;
  user.given.insert("--spp");
  EXPECT_EQ(argsOf(planRender(f, pilot, user)), "--method pt --spp 8");
}

// A budget that fits several renders of a many-light candidate runs them, averaged, as its prediction
// assumed; the user's --time is the whole plan's, so the render gets what the pilot left of it.
TEST(AutoPlan, TheChosenCandidateRunsTheRendersItsBudgetFitsAndTheTimeCountsThePilot) {
  const SceneFeatures f = glossySpotScene();
  PilotFacts pilot = measured(0.01, 0.01, 0.6, 0.2);
  RenderSettings user = lights(4096);
  CandidateEstimate vsl;
  vsl.name = "--method vsl";
  vsl.settings = planRender(f, pilot, user).settings;
  vsl.renderMs = 1000;
  vsl.varianceRelMse = 0.01;
  pilot.candidates = {vsl};
  pilot.candidateBudget = 3500;
  pilot.wallMs = 1500;
  AutoPlan plan = planRender(f, pilot, user);
  EXPECT_EQ(plan.settings.progressive.iterations, 3u);
  EXPECT_TRUE(hasDecision(plan, "method", "--method vsl, 3 renders averaged"));
  EXPECT_FALSE(plan.settings.progressive.seconds);

  user.progressive.seconds = 4.0;
  user.given.insert("--time");
  plan = planRender(f, pilot, user);
  ASSERT_TRUE(plan.settings.progressive.seconds);
  EXPECT_DOUBLE_EQ(*plan.settings.progressive.seconds, 2.5);
  EXPECT_FALSE(plan.settings.progressive.iterations);  // --time runs until it, not a count
  EXPECT_TRUE(hasDecision(plan, "time", "--time 2.5 for the render"));
  pilot.wallMs = 9000;  // a pilot past the time asked for: one render
  EXPECT_DOUBLE_EQ(*planRender(f, pilot, user).settings.progressive.seconds, 0.01);
  // A render without noise (a camera that sees no light) is not repeated.
  pilot.candidates[0].varianceRelMse = 0;
  EXPECT_EQ(rendersInBudget(pilot.candidates[0], 3500), 1u);
  EXPECT_EQ(rendersInBudget(vsl, 3500), 3u);
}

// To --target-error, the candidates are compared by the time each is predicted to take to reach it (its
// bias leaves its noise less room); the path tracer's samples are split into iterations the progressive
// estimate can stop, and a biased pick runs until its noise is what its bias leaves of the target.
TEST(AutoPlan, ToATargetErrorTheFastestToReachItRuns) {
  const SceneFeatures f = glossySpotScene();
  PilotFacts pilot = measured(0.01, 0.01, 0.6, 0.2);
  RenderSettings user = lights(4096);
  user.progressive.targetRelMse = 0.004;
  user.given.insert("--target-error");
  CandidateEstimate vsl;
  vsl.name = "--method vsl";
  vsl.settings = planRender(f, pilot, user).settings;
  vsl.renderMs = 1000;
  vsl.varianceRelMse = 0.01;
  vsl.biasRelMse = 0.002;  // 5 renders to 0.004: 5 s
  vsl.meanRatio = {0.996, 0.997, 0.998};
  vsl.meanRatioError = {0.001, 0.001, 0.001};
  const CandidateEstimate compensated = compensatedPointsBeside(vsl.settings, 1200, 0.02);  // 5 renders: 6 s
  const CandidateEstimate pt = pathTracerBeside(vsl.settings, 40, 4000, 0.004);              // one render: 4 s
  pilot.candidates = {vsl, compensated, pt};
  pilot.candidateBudget = CandidateBudget(1000, 0.004);
  AutoPlan plan = planRender(f, pilot, user);
  EXPECT_EQ(plan.chosenCandidate, 2u);
  EXPECT_EQ(argsOf(plan), "--method pt --spp 5 --target-error 0.004");  // 40 spp in kTargetIterations iterations
  ASSERT_TRUE(plan.settings.progressive.targetRelMse);
  EXPECT_DOUBLE_EQ(*plan.settings.progressive.targetRelMse, 0.004);
  EXPECT_FALSE(plan.settings.progressive.iterations);
  // The path tracer slower: the spheres reach it first, and run to the noise their bias leaves.
  pilot.candidates[2].renderMs = 8000;
  plan = planRender(f, pilot, user);
  EXPECT_EQ(plan.chosenCandidate, 0u);
  EXPECT_TRUE(hasDecision(plan, "method", "--method vsl, 5 renders averaged (predicted)"));
  EXPECT_TRUE(hasDecision(plan, "target", "--target-error 0.002 for the render"));
  EXPECT_DOUBLE_EQ(*plan.settings.progressive.targetRelMse, 0.002);
  // A target below the spheres' bias: of those that reach it, the fastest (compensated: 20 renders, 24 s;
  // the path tracer: 4, 32 s); the table says which do not reach it.
  user.progressive.targetRelMse = 0.001;
  pilot.candidateBudget = CandidateBudget(1000, 0.001);
  plan = planRender(f, pilot, user);
  EXPECT_EQ(plan.chosenCandidate, 1u);
  EXPECT_DOUBLE_EQ(*plan.settings.progressive.targetRelMse, 0.001);
  EXPECT_TRUE(std::none_of(plan.decisions.begin(), plan.decisions.end(),
                           [](const PlanDecision& d) { return d.topic == "target"; }));
  EXPECT_NE(describeCandidates(plan.candidates, plan.candidateBudget, 1).find("does not reach relMSE 0.001"),
            std::string::npos);
  EXPECT_EQ(rendersInBudget(pilot.candidates[0], pilot.candidateBudget), kMaxRenders);
}

TEST(SceneFeatures, FeatureBitsNameWhatTheShadersKeep) {
  SceneFeatures cornell = analyseScene(loadGltf(scenePath("cornell-box.gltf")));
  EXPECT_EQ(sceneFeatureBits(cornell), gpu::SCENE_FEATURE_TRIANGLE_LIGHTS);  // Lambert, untextured, one area light
  SceneFeatures kitchen = analyseScene(loadGltf(scenePath("kitchen.gltf")));
  EXPECT_EQ(sceneFeatureBits(kitchen),
            gpu::SCENE_FEATURE_ANISOTROPY | gpu::SCENE_FEATURE_SPECULAR_LOBE | gpu::SCENE_FEATURE_SPOT_LIGHTS);
  EXPECT_EQ(describeFeatureBits(0), "none");
  EXPECT_EQ(describeFeatureBits(gpu::SCENE_FEATURE_EMISSIVE_TEXTURE | gpu::SCENE_FEATURE_POINT_LIGHTS),
            "emission textures, point lights");
}

}  // namespace
}  // namespace manylight::test
