// The methods and their settings on the host alone, with no Vulkan device: options parse into typed
// settings and back, every ladder and bench case runs its own method's options, what does not apply is
// named from what the method's plan reads, and the many-light plan holds the stages its settings call for.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <set>

#include "eval/bench.h"
#include "eval/sweep.h"
#include "render/many_light/pipeline.h"
#include "render/methods/method_table.h"
#include "render/methods/run_method.h"
#include "render/passes.h"
#include "scene/gltf_loader.h"
#include "test_support.h"

namespace manylight::test {
namespace {

SceneFeatures cornellFeatures() {
  static const SceneFeatures f = analyseScene(loadGltf(kCornell));
  return f;
}

MethodPlan plan(const std::string& args, const SceneFeatures& scene = cornellFeatures()) {
  return planMethod(parseRenderSettings(args), scene);
}

TEST(Methods, NamesAndOptionsAreUnique) {
  std::set<std::string> names, options;
  for (const MethodName& m : methodNames()) EXPECT_TRUE(names.insert(m.name).second) << m.name;
  for (const Option<RenderSettings>& o : RenderSettings::options()) {
    EXPECT_TRUE(options.insert(o.name).second) << o.name;
    EXPECT_FALSE(o.group.empty()) << o.name;
  }
  EXPECT_EQ(names, (std::set<std::string>{"auto", "pt", "vpl", "vsl", "mrcs", "lightcuts", "stochastic-lightcuts"}));
  EXPECT_THROW(parseRenderSettings("--method bogus"), UsageError);
  EXPECT_EQ(parseRenderSettings("").method, Method::Auto);  // the default: the automatic plan
}

// Serialise -> parse -> serialise is the identity, for every preset and for settings drawn at random
// from every option's values: the argument string holds every setting that differs from the preset.
TEST(Settings, ArgumentsRoundTrip) {
  std::vector<RenderSettings> cases;
  for (const MethodName& m : methodNames()) cases.push_back(presetSettings(m.method));
  cases.push_back(parseRenderSettings(
      "--method mrcs --light-model vsl --lights 100000 --clamp 0.25 --compensate --visibility hybrid --spp 1 "
      "--rows 77 --columns 300 --near-field off --direct-spp 5 --caustics vpls --near-mirrors gather --time 2.5"));
  cases.push_back(parseRenderSettings("--method pt --spp 946 --max-depth 3 --sampler independent --width 33 --seed 0"));
  const OptionTable<RenderSettings>& table = RenderSettings::options();
  std::mt19937 rng(5);
  for (int i = 0; i < 50; ++i) {  // one random value for a random third of the options
    RenderSettings s = presetSettings(methodNames()[rng() % methodNames().size()].method);
    for (const Option<RenderSettings>& o : table) {
      if (o.name == "--method" || rng() % 3) continue;
      std::string value = o.isFlag() ? "" : o.valueName.find('|') != std::string::npos
                                               ? o.valueName.substr(0, o.valueName.find('|'))
                                               : std::to_string(2 + rng() % 7);
      if (o.name == "--clamp" || o.name == "--compensation-share" || o.name == "--cut-error") value = "0.5";
      if (o.name == "--crop") value = "1,2," + std::to_string(3 + rng() % 7) + ",9";
      o.parse(s, value);
    }
    cases.push_back(s);
  }
  for (const RenderSettings& s : cases) {
    const std::string args = formatRenderArguments(s);
    const std::string again = formatRenderArguments(parseRenderSettings(args));
    EXPECT_EQ(again, args);
    EXPECT_EQ(renderSettingsJson(parseRenderSettings(args)), renderSettingsJson(s)) << args;
  }
}

// Only the options a user can give are options: a progressive iteration's state is a typed field.
TEST(Settings, HelpListsOnlyUserOptions) {
  const std::string help = formatHelp(RenderSettings::options(), RenderSettings{});
  for (const char* internal : {"--iteration-index", "--pixel-seed"}) EXPECT_EQ(help.find(internal), std::string::npos);
  EXPECT_THROW(parseRenderSettings("--iteration-index 3"), UsageError);
  for (const char* option : {"--method", "--lights", "--light-model", "--light-selection", "--clamp", "--caustics"})
    EXPECT_NE(help.find(option), std::string::npos) << option;
}

// A ladder's rungs and a bench case's args run the method that lists them, and every option they give
// applies.
TEST(Methods, EveryLadderAndBenchCaseUsesOnlyOptionsItsMethodReads) {
  for (const MethodLadder& l : methodLadders()) {
    ASSERT_FALSE(l.rungs.empty()) << l.name;
    for (const LadderRung& r : l.rungs) {
      RenderSettings s = parseRenderSettings(formatRenderArguments(r.settings));
      EXPECT_TRUE(planMethod(s, cornellFeatures()).unused.empty()) << l.name << ": " << formatRenderArguments(s);
    }
    EXPECT_EQ(sweepLadder({l.name}).size(), l.rungs.size()) << l.name;
  }
  try {
    sweepLadder({"pt", "bogus"});
    ADD_FAILURE() << "an unknown ladder was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("vpl-compensated"), std::string::npos) << e.what();
  }
  size_t cases = 0;
  for (const MethodBenchCase& c : methodBenchCases()) {
    ++cases;
    const std::string path = std::string(MANYLIGHT_SOURCE_DIR) + "/scenes/" + c.scene;
    ASSERT_TRUE(std::filesystem::exists(path)) << c.scene;
    RenderSettings s = parseRenderSettings(c.args);
    if (s.method != Method::Auto) {
      EXPECT_TRUE(planMethod(s, analyseScene(loadGltf(path))).unused.empty()) << c.args;
    }
    const BenchSuite& suite = findBenchSuite(c.suite);
    EXPECT_EQ(std::count_if(suite.cases.begin(), suite.cases.end(), [&](const BenchCase& b) { return b.name == c.name; }), 1)
        << c.name;
  }
  size_t inSuites = 0;
  for (const BenchSuite& s : benchSuites()) inSuites += s.cases.size();
  EXPECT_EQ(inSuites, cases);
}

// "Does not apply" comes from what the method's plan read: an option of a group no stage of it reads is
// named, and one it reads is not, whichever preset it came with.
TEST(Methods, WhatDoesNotApplyIsWhatThePlanDidNotRead) {
  std::vector<std::string> warnings = plan("--method pt --lights 16 --compensate").unused;
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("--lights does not apply to --method pt"), std::string::npos) << warnings[0];
  EXPECT_TRUE(plan("--method vpl --lights 16").unused.empty());
  EXPECT_EQ(plan("--method vpl --max-depth 3").unused.size(), 1u);
  // Spherical lights read the caustics' and the near mirrors' settings like any many-light render
  // (before, both were said to be ignored and both ran); they read no compensation.
  const MethodPlan vsl = plan("--method vsl --caustics vpls --near-mirrors gather --compensate",
                              analyseScene(loadGltf(kCornerLight)));
  ASSERT_EQ(vsl.unused.size(), 1u);
  EXPECT_NE(vsl.unused[0].find("--compensate does not apply"), std::string::npos) << vsl.unused[0];
  const nlohmann::json json = renderSettingsJson(vsl.settings, vsl.read);
  EXPECT_EQ(json["caustics"], "vpls");
  EXPECT_EQ(json["near_mirrors"], "gather");
  EXPECT_FALSE(json.contains("compensate"));
  // Shadow maps' size does not apply to shadow rays; the rows' options only to row-column sampling.
  EXPECT_EQ(plan("--method vpl --visibility ray --shadow-map-size 64").unused.size(), 1u);
  EXPECT_EQ(plan("--method vpl --rows 64").unused.size(), 1u);
  EXPECT_TRUE(plan("--method vpl --light-selection row-column --rows 64").unused.empty());
  EXPECT_TRUE(plan("--method auto --pilot-lights 0 --lights 16").unused.empty());
}

// Bad values are refused where they are parsed, each range checked against the method that reads it.
TEST(Methods, BadValuesAreUsageErrors) {
  EXPECT_THROW(parseRenderSettings("--method pt --lights 0"), UsageError);
  EXPECT_TRUE(plan("--method pt --spp 2048").unused.empty());  // a path tracer's 2048 spp
  EXPECT_THROW(plan("--method vpl --spp 2048"), UsageError);   // 2048 primary hits a pixel: too many
  EXPECT_TRUE(plan("--method mrcs --spp 2").unused.empty());  // row-column sampling, antialiased
  EXPECT_THROW(plan("--method vpl --spp 4 --direct-spp 2"), UsageError);
  EXPECT_THROW(parseRenderSettings("--method vpl --clamp -1"), UsageError);
  EXPECT_THROW(parseRenderSettings("--method vpl --max-depth 99999"), UsageError);
}

// Option parsing, on its own: both spellings, defaults, ranges, choices, flags, and the mistakes.
TEST(Options, ParseBothSpellingsDefaultsAndMistakes) {
  const OptionTable<RenderSettings>& table = RenderSettings::options();
  ArgumentList args = splitArguments(table, {"--method", "vpl", "--lights=300", "--spp", "2", "--compensate", "scene.gltf"});
  RenderSettings p = parseRenderSettings(args);
  EXPECT_EQ(p.manyLight.lights.count, 300u);
  EXPECT_EQ(p.frame.samplesPerPixel, 2u);
  EXPECT_TRUE(p.manyLight.compensation.enabled);
  EXPECT_FALSE(p.manyLight.clamp.clamp);  // unset: the light model decides
  EXPECT_EQ(args.positional, std::vector<std::string>{"scene.gltf"});
  EXPECT_EQ(p.given, (std::set<std::string>{"--method", "--lights", "--spp", "--compensate"}));
  EXPECT_FALSE(p.manyLight.model.diffuseEmission);
  EXPECT_THROW(parseRenderSettings("--lights -5"), UsageError);
  EXPECT_THROW(parseRenderSettings("--lights many"), UsageError);
  EXPECT_THROW(parseRenderSettings("--frobnicate 1"), UsageError);
  EXPECT_THROW(parseRenderSettings("--spp 1 --spp 2"), UsageError);
  EXPECT_THROW(parseRenderSettings("--compensate=yes"), UsageError);
  EXPECT_THROW(parseRenderSettings("--lights"), UsageError);  // needs a value
  EXPECT_THROW(parseRenderSettings("--clamp x"), UsageError);
  EXPECT_THROW(parseRenderSettings("--vpl-emission glossy"), UsageError);
  // Order does not matter: the preset comes first whatever its place.
  EXPECT_EQ(formatRenderArguments(parseRenderSettings("--lights 8 --method vsl")),
            formatRenderArguments(parseRenderSettings("--method vsl --lights 8")));
}

TEST(Methods, SettingsNameEveryOptionTheyRunWith) {
  const MethodPlan vpl = plan("--method vpl --lights 300 --visibility ray");
  const nlohmann::json json = renderSettingsJson(vpl.settings, vpl.read);
  EXPECT_EQ(json["method"], "vpl");
  EXPECT_EQ(json["lights"], 300);
  EXPECT_EQ(json["visibility"], "ray");
  EXPECT_EQ(json["clamp"], "auto");  // resolved: what ran
  EXPECT_EQ(json["spp"], 1);
  EXPECT_FALSE(json.contains("shadow_map_size"));  // not read with shadow rays
  const MethodPlan pt = plan("--method pt --spp 8");
  const nlohmann::json ptJson = renderSettingsJson(pt.settings, pt.read);
  EXPECT_EQ(ptJson["spp"], 8);
  EXPECT_EQ(ptJson["max_depth"], 0);
  EXPECT_FALSE(ptJson.contains("lights"));
}

ManyLightPlan manyLight(const std::string& args) {
  GroupsRead read;
  RenderSettings s = parseRenderSettings(args);
  return planManyLight(s.frame, SettingsView(s.manyLight, read), cornellFeatures(), s.iteration);
}

// The plan of stages: shadow maps only where visibility uses them, the compensation stages only with
// compensation (and point lights), the spheres' radii with spherical lights, the rows, clustering and
// near field with row-column sampling; every stage's passes named from the one table.
TEST(ManyLightPlan, HoldsTheStagesItsSettingsCallFor) {
  using enum Stage;
  const ManyLightPlan plain = manyLight("--method vpl");  // shadow rays by default
  EXPECT_EQ(plain.stages, (std::vector<Stage>{PrimaryHits, LightSet, Gather, Resolve}));
  EXPECT_EQ(describePlan(plain), "per sample: trace_primary; generate_vpls; per 256 lights: gather_vpls; resolve_image");
  const ManyLightPlan maps = manyLight("--method vpl --visibility shadow-map");
  EXPECT_EQ(maps.stages, (std::vector<Stage>{PrimaryHits, LightSet, ShadowMaps, Gather, Resolve}));
  EXPECT_EQ(describePlan(maps),
            "per sample: trace_primary; generate_vpls; per 256 lights: render_shadow_maps, gather_vpls; resolve_image");
  EXPECT_EQ(manyLight("--method vpl --visibility hybrid").stages,
            (std::vector<Stage>{PrimaryHits, LightSet, ShadowMaps, Gather, Resolve}));
  EXPECT_EQ(manyLight("--method vpl --compensate").stages,
            (std::vector<Stage>{PrimaryHits, CompensationPaths, LightSet, Gather, GatherCompensation, Resolve}));
  EXPECT_EQ(manyLight("--method vsl --compensate --visibility shadow-map").stages,
            (std::vector<Stage>{PrimaryHits, LightSet, SphereRadii, ShadowMaps, Gather, Resolve}));
  EXPECT_EQ(manyLight("--method mrcs").stages,
            (std::vector<Stage>{PrimaryHits, LightSet, NearField, Rows, Clustering, Gather, GatherNear, Resolve}));
  EXPECT_EQ(manyLight("--method mrcs --light-model vsl").stages,  // unclamped: no near field
            (std::vector<Stage>{PrimaryHits, LightSet, SphereRadii, Rows, Clustering, Gather, Resolve}));
  EXPECT_EQ(manyLight("--method mrcs --column-selection uniform --near-field off --visibility shadow-map").stages,
            (std::vector<Stage>{PrimaryHits, LightSet, Clustering, ShadowMaps, Gather, Resolve}));
  EXPECT_EQ(manyLight("--method vpl --direct-spp 4").stages.back(), Resolve);
  EXPECT_TRUE(manyLight("--method vpl --direct-spp 4").has(DirectOnlySamples));
  EXPECT_EQ(manyLight("--method vpl").lights.residency, LightResidency::Streamed);
  EXPECT_EQ(manyLight("--method vsl").lights.residency, LightResidency::Resident);
  EXPECT_EQ(manyLight("--method vsl").clamp.mode, ClampMode::Off);
  EXPECT_EQ(manyLight("--method vsl --clamp auto").clamp.mode, ClampMode::Auto);
  EXPECT_EQ(manyLight("--method vpl --light-model vsl").clamp.mode, ClampMode::Off);  // the light model decides
}

// The primary hits of as many samples as 1 GiB holds (116 bytes a pixel and sample) are held at once;
// a frame that holds fewer than its samples renders them in groups, and says so.
TEST(ManyLightPlan, HoldsThePrimaryHitsOfTheSamplesThatFitAndGroupsTheRest) {
  EXPECT_EQ(manyLight("--method vpl --spp 16 --width 256 --height 256").sampleGroups(), 1u);
  const ManyLightPlan fullHd = manyLight("--method vpl --spp 16 --width 1920 --height 1080");  // 230 MiB a sample
  EXPECT_EQ(fullHd.samplesPerGroup, 4u);
  EXPECT_EQ(fullHd.sampleGroups(), 4u);
  const ManyLightPlan uhd = manyLight("--method vsl --spp 16 --width 3840 --height 2160");  // 918 MiB a sample
  EXPECT_EQ(uhd.samplesPerGroup, 1u);
  EXPECT_EQ(uhd.sampleGroups(), 16u);
  EXPECT_NE(describeStages(uhd).find("16 groups of 1 sample, each gathering every light"), std::string::npos) << describeStages(uhd);
  EXPECT_EQ(manyLight("--method vpl --spp 3 --width 8192 --height 8192").samplesPerGroup, 1u);  // refused at the buffer
  EXPECT_EQ(manyLight("--method vpl --spp 5 --width 1920 --height 1080").sampleGroups(), 2u);  // 4 + 1
}

// A cost model that reads a pass by a name no pass has is a bug, not a free pass: the pilot's lookups
// throw (before, a renamed pass read 0 ms and silently zeroed the automatic plan's cost model).
TEST(Passes, APassNoRenderHadIsAnErrorNotZero) {
  std::vector<PassTiming> timings = {{passName(Pass::TracePrimary), 2.0}, {passName(Pass::GatherVpls), 5.0}};
  EXPECT_EQ(passMilliseconds(timings, Pass::GatherVpls), 5.0);
  EXPECT_THROW(passMilliseconds(timings, Pass::RenderShadowMaps), std::logic_error);
  timings[1].name = "gather_lights";  // renamed where it is recorded, not in the table
  EXPECT_THROW(passMilliseconds(timings, Pass::GatherVpls), std::logic_error);
  std::set<std::string> names;
  for (int p = 0; p <= int(Pass::AutoPilot); ++p) EXPECT_TRUE(names.insert(passName(Pass(p))).second) << passName(Pass(p));
}

// --clamp progressive: iteration I clamps as a render of (I + 1) times the lights, so c grows with the
// lights traced so far; outside a progressive render (iteration 0) it is the automatic clamp.
TEST(ManyLightPlan, ProgressiveClampGrowsWithTheIteration) {
  SceneSummary summary;
  summary.surfaceArea = 10;
  auto clampAt = [&](const std::string& args, std::optional<uint32_t> iteration) {
    RenderSettings s = parseRenderSettings("--method vpl --lights 256 " + args);
    if (iteration) s.iteration = ProgressiveIteration{*iteration, 1};
    GroupsRead read;
    return clampValue(planManyLight(s.frame, SettingsView(s.manyLight, read), cornellFeatures(), s.iteration), summary);
  };
  EXPECT_FLOAT_EQ(clampAt("--clamp progressive", std::nullopt), clampAt("--clamp auto", std::nullopt));
  EXPECT_FLOAT_EQ(clampAt("--clamp progressive", 3), automaticClampValue(1024, 10));
  EXPECT_FLOAT_EQ(clampAt("--clamp auto", 3), automaticClampValue(256, 10));  // auto stays
}

}  // namespace
}  // namespace manylight::test
