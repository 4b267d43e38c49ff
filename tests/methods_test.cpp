// The method table (methods.h) on the host alone, with no Vulkan device: every method's options,
// ladders and bench cases are consistent, and option validation names what does not apply.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "eval/bench.h"
#include "render/many_light/instant_radiosity.h"
#include "render/methods.h"
#include "eval/sweep.h"

namespace manylight {
namespace {

TEST(Methods, NamesAndOptionsAreUnique) {
  std::set<std::string> names, options;
  for (const MethodEntry* m : methodRegistry()) EXPECT_TRUE(names.insert(m->name).second) << m->name;
  for (const OptionSpec& o : methodOptions()) EXPECT_TRUE(options.insert(o.name).second) << o.name;
  EXPECT_EQ(methodNames(), (std::vector<std::string>{"auto", "pt", "vpl", "vsl", "mrcs"}));
  EXPECT_THROW(findMethod("bogus"), UsageError);
  EXPECT_EQ(parseMethodArgs("").text("--method"), "auto");  // the default: the automatic plan
}

// A ladder's or a bench case's args must run the method that lists them, and use no other's options.
void expectOwnArgs(const MethodEntry& m, const std::string& args, const std::string& what) {
  ParsedOptions parsed = parseMethodArgs(args);
  EXPECT_EQ(parsed.text("--method"), m.name) << what << ": " << args;
  EXPECT_TRUE(validateMethodOptions(m.name, parsed).empty()) << what << ": " << args;
  EXPECT_FALSE(m.settings(parsed).empty()) << what;
}

TEST(Methods, EveryLadderRunsItsOwnMethodAndIsFoundByName) {
  for (const MethodEntry* m : methodRegistry())
    for (const MethodLadder& l : m->ladders) {
      ASSERT_FALSE(l.settings.empty()) << l.name;
      for (const MethodSetting& s : l.settings) expectOwnArgs(*m, s.args, l.name);
      EXPECT_EQ(sweepLadder({l.name}).size(), l.settings.size()) << l.name;
    }
  try {
    sweepLadder({"pt", "bogus"});
    ADD_FAILURE() << "an unknown ladder was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("vpl-compensated"), std::string::npos) << e.what();
  }
}

TEST(Methods, EveryBenchCaseIsInASuiteAndItsSceneExists) {
  size_t cases = 0;
  for (const MethodEntry* m : methodRegistry())
    for (const MethodBenchCase& c : m->benchCases) {
      ++cases;
      expectOwnArgs(*m, c.args, c.name);
      EXPECT_TRUE(std::filesystem::exists(std::string(MANYLIGHT_SOURCE_DIR) + "/scenes/" + c.scene)) << c.scene;
      const BenchSuite& suite = findBenchSuite(c.suite);
      EXPECT_EQ(std::count_if(suite.cases.begin(), suite.cases.end(), [&](const BenchCase& b) { return b.name == c.name; }), 1)
          << c.name;
    }
  size_t inSuites = 0;
  for (const BenchSuite& s : benchSuites()) inSuites += s.cases.size();
  EXPECT_EQ(inSuites, cases);
}

TEST(Methods, OptionsOfAnotherMethodAreValidatedAndNamed) {
  std::vector<std::string> warnings = validateMethodOptions("pt", parseMethodArgs("--method pt --lights 16 --compensate"));
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("--lights does not apply to --method pt"), std::string::npos) << warnings[0];
  EXPECT_TRUE(validateMethodOptions("vpl", parseMethodArgs("--method vpl --lights 16")).empty());
  EXPECT_EQ(validateMethodOptions("vpl", parseMethodArgs("--method vpl --max-depth 3")).size(), 1u);
  EXPECT_THROW(validateMethodOptions("pt", parseMethodArgs("--method pt --lights 0")), UsageError);
  // A shared option is checked against the method that runs: 2048 spp is a path tracer's, not a VPL
  // render's (whose limit of 1024 primary hits used to refuse it for --method pt).
  EXPECT_TRUE(validateMethodOptions("pt", parseMethodArgs("--method pt --spp 2048")).empty());
  EXPECT_THROW(validateMethodOptions("vpl", parseMethodArgs("--method vpl --spp 2048")), UsageError);
  EXPECT_THROW(validateMethodOptions("vpl", parseMethodArgs("--method vpl --clamp -1")), UsageError);
  EXPECT_THROW(validateMethodOptions("vpl", parseMethodArgs("--method vpl --max-depth 99999")), UsageError);
}

// Option parsing, on its own: both spellings, defaults, ranges, choices, flags, and the mistakes.
TEST(Options, ParseBothSpellingsDefaultsAndMistakes) {
  ParsedOptions p = parseMethodArgs("--method vpl --lights=300 --spp 2 --compensate scene.gltf");
  EXPECT_EQ(p.integer("--lights", 1, 1000), 300u);
  EXPECT_EQ(p.integer("--spp", 1, 10), 2u);
  EXPECT_TRUE(p.has("--compensate"));
  EXPECT_FALSE(p.has("--clamp"));
  EXPECT_EQ(p.text("--clamp"), "auto");  // the declared default
  EXPECT_EQ(p.positional, std::vector<std::string>{"scene.gltf"});
  EXPECT_EQ(p.choice("--vpl-emission", {"brdf", "diffuse"}), "brdf");
  EXPECT_THROW(p.integer("--lights", 1, 100), UsageError);   // 300 is outside
  EXPECT_THROW(p.choice("--method", {"pt"}), UsageError);     // vpl is not a choice
  EXPECT_THROW(parseMethodArgs("--lights -5").integer("--lights", 1, 10), UsageError);
  EXPECT_THROW(parseMethodArgs("--lights many").integer("--lights", 1, 10), UsageError);
  EXPECT_THROW(parseMethodArgs("--frobnicate 1"), UsageError);
  EXPECT_THROW(parseMethodArgs("--spp 1 --spp 2"), UsageError);
  EXPECT_THROW(parseMethodArgs("--compensate=yes"), UsageError);
  EXPECT_THROW(parseMethodArgs("--lights"), UsageError);  // needs a value
  EXPECT_THROW(parseMethodArgs("--clamp x").number("--clamp", 0, 1), UsageError);
}

TEST(Methods, SettingsNameEveryOptionTheyRunWith) {
  nlohmann::json vpl = findMethod("vpl").settings(parseMethodArgs("--method vpl --lights 300 --visibility ray"));
  EXPECT_EQ(vpl["method"], "vpl");
  EXPECT_EQ(vpl["lights"], 300);
  EXPECT_EQ(vpl["visibility"], "ray");
  nlohmann::json pt = findMethod("pt").settings(parseMethodArgs("--method pt --spp 8"));
  EXPECT_EQ(pt["spp"], 8);
  EXPECT_EQ(pt["max_depth"], 0);
}

// The plan of stages instant radiosity runs: shadow maps only where visibility uses them, the
// compensation stages only with compensation, every stage a pass name the stats and timestamps use.
TEST(Methods, InstantRadiosityPlansTheStagesItsSettingsCallFor) {
  using enum IrStage;
  InstantRadiositySettings s;
  InstantRadiosityPlan plain = planInstantRadiosity(s);
  EXPECT_EQ(plain.perSample, std::vector<IrStage>({PrimaryHits}));
  EXPECT_EQ(plain.perMapBatch, std::vector<IrStage>({ShadowMaps, GatherPixels}));
  EXPECT_EQ(describePlan(plain),
            "per sample: trace_primary; generate_vpls, then per 256 lights: render_shadow_maps, gather_vpls; "
            "then resolve_image");

  s.visibility = VplVisibility::Ray;
  EXPECT_EQ(planInstantRadiosity(s).perMapBatch, std::vector<IrStage>({GatherPixels}));
  for (VplVisibility v : {VplVisibility::Hybrid, VplVisibility::Compare}) {
    s.visibility = v;
    EXPECT_EQ(planInstantRadiosity(s).perMapBatch, std::vector<IrStage>({ShadowMaps, GatherPixels}));
  }

  s.visibility = VplVisibility::ShadowMap;
  s.compensate = true;
  InstantRadiosityPlan compensated = planInstantRadiosity(s);
  EXPECT_EQ(compensated.perSample, std::vector<IrStage>({PrimaryHits, CompensationPaths}));
  EXPECT_EQ(compensated.perMapBatch, std::vector<IrStage>({ShadowMaps, GatherPixels, GatherReceivers}));
  std::set<std::string> names;
  for (IrStage stage : {PrimaryHits, CompensationPaths, ShadowMaps, GatherPixels, GatherReceivers})
    names.insert(stageName(stage));
  EXPECT_EQ(names, std::set<std::string>({"trace_primary", "trace_compensation", "render_shadow_maps",
                                          "gather_vpls", "gather_compensation"}));
}

}  // namespace
}  // namespace manylight

namespace manylight {
namespace {

// --clamp progressive: iteration I clamps as a render of (I + 1) times the lights, so c grows with the
// lights traced so far; outside a progressive render (iteration 0) it is the automatic clamp.
TEST(Methods, ProgressiveClampGrowsWithTheIteration) {
  SceneSummary summary;
  summary.surfaceArea = 10;
  auto clampAt = [&](const std::string& args) {
    return effectiveClampValue(instantRadiositySettings(parseMethodArgs("--method vpl --lights 256 " + args)), summary);
  };
  EXPECT_FLOAT_EQ(clampAt("--clamp progressive"), clampAt("--clamp auto"));
  EXPECT_FLOAT_EQ(clampAt("--clamp progressive --iteration-index 3"), automaticClampValue(1024, 10));
  EXPECT_FLOAT_EQ(clampAt("--clamp auto --iteration-index 3"), automaticClampValue(256, 10));  // auto stays
}

}  // namespace
}  // namespace manylight
