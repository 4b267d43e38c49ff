// The manylight binary as a user runs it: exit codes, messages, and the files it writes.
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eval/bench.h"
#include "render/image.h"
#include "render/image_compare.h"
#include "scene_builder.h"
#include "render/methods/method_table.h"
#include "render/settings/render_settings.h"
#include "test_support.h"

namespace manylight::test {
namespace {

struct CliRun {
  int exitCode;
  std::string output;  // stdout and stderr together
};

CliRun manylight(const std::string& args) {
  // One log per test: ctest runs the tests of this file in parallel processes.
  std::string log = tempDir(std::string("cli-log-") + ::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                    "/out.txt";
  int status = std::system((std::string(MANYLIGHT_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, std::string(std::istreambuf_iterator<char>(in), {})};
}


TEST(Cli, UsageErrorsExitTwoWithOneLine) {
  for (const char* args : {"", "bogus", "render", "render scene.gltf", "render --frobnicate x.gltf -o x.exr"}) {
    CliRun r = manylight(args);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.output;
    EXPECT_FALSE(r.output.empty()) << args;
  }
  CliRun spp = manylight("render " + kCornell + " -o x.exr --spp lots");
  EXPECT_EQ(spp.exitCode, 2);
  EXPECT_NE(spp.output.find("--spp: expected an integer"), std::string::npos) << spp.output;
  CliRun zero = manylight("render " + kCornell + " -o x.exr --width 0");
  EXPECT_EQ(zero.exitCode, 2);
  EXPECT_NE(zero.output.find("--width: 0 is outside [1, 16384]"), std::string::npos) << zero.output;
}

TEST(Cli, HelpListsEveryOptionWithItsDefault) {
  CliRun r = manylight("render --help");
  EXPECT_EQ(r.exitCode, 0);
  for (const char* option : {"--output", "--method", "--spp", "--width", "--height", "--seed", "--max-depth", "--camera",
                             "--lights", "--clamp", "--vpl-emission", "--visibility", "--shadow-map-size",
                             "--direct-samples", "--device", "--png", "--stats", "--validate"})
    EXPECT_NE(r.output.find(option), std::string::npos) << option;
  EXPECT_NE(r.output.find("default: 64 for pt"), std::string::npos);
  EXPECT_NE(r.output.find("(default: 4096)"), std::string::npos);
  // Only what a user sets: a progressive iteration's state is no option.
  for (const char* internal : {"--iteration-index", "--pixel-seed"}) EXPECT_EQ(r.output.find(internal), std::string::npos);
}

TEST(Cli, SceneErrorsNameTheFileAndExitTwo) {
  CliRun missing = manylight("render /no/such/scene.gltf -o x.exr");
  EXPECT_EQ(missing.exitCode, 2);
  EXPECT_NE(missing.output.find("/no/such/scene.gltf: file not found"), std::string::npos) << missing.output;

  GltfBuilder b;
  b.addMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 9}, -1);
  std::string path = b.write(tempDir("cli-bad") + "/bad.gltf");
  CliRun bad = manylight("render " + path + " -o x.exr");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.output.find("/meshes/0/primitives/0/indices"), std::string::npos) << bad.output;
}

// The exit code a command gives and a phrase its output must hold.
void expectExit(const std::string& args, int exitCode, const std::string& phrase) {
  CliRun r = manylight(args);
  EXPECT_EQ(r.exitCode, exitCode) << args << ": " << r.output;
  EXPECT_NE(r.output.find(phrase), std::string::npos) << args << ": expected '" << phrase << "' in " << r.output;
}

// An output that cannot be written, or of the wrong type, is refused before the scene is even loaded
// (it used to fail after the whole render, with exit 1; `-o x.png` wrote EXR data into a .png).
TEST(Cli, OutputsAreCheckedBeforeRendering) {
  const std::string render = "render " + kCornell + " --spp 1 --width 8 --height 8 ";
  expectExit(render + "-o /no/such/folder/x.exr", 2, "/no/such/folder does not exist");
  expectExit(render + "-o x.png", 2, "must end in .exr");
  expectExit(render + "-o x.exr --stats /no/such/folder/s.json", 2, "--stats");
}

// Method options are validated whatever the method, and those it does not use are named in a warning.
TEST(Cli, OptionsOfAnotherMethodAreCheckedAndWarnedAbout) {
  const std::string render = "render " + kCornell + " --method pt --spp 1 --width 8 --height 8 ";
  expectExit(render + "-o x.exr --lights -5", 2, "--lights");
  expectExit(render + "-o " + tempDir("cli-unused") + "/x.exr --lights 16", 0, "--lights does not apply to --method pt");
}

TEST(Cli, ADeviceThatIsNotThereExitsThree) {
  expectExit("render " + kCornell + " -o x.exr --device 99 --spp 1 --width 8 --height 8", 3, "does not match --device 99");
}

TEST(Cli, RenderWritesExrPngAndStats) {
  std::string dir = tempDir("cli-render");
  CliRun r = manylight("render " + kCornell + " --method pt --spp 4 --width 40 --height 30 --validate -o " + dir +
                    "/out.exr --png " + dir + "/out.png --stats " + dir + "/stats.json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::map<std::string, std::string> attributes;
  Image image = readExr(dir + "/out.exr", &attributes);
  EXPECT_EQ(image.width, 40u);
  EXPECT_EQ(image.height, 30u);
  EXPECT_EQ(attributes["manylight.method"], "pt");
  EXPECT_EQ(attributes["manylight.spp"], "4");
  EXPECT_EQ(attributes["manylight.scene"], "cornell-box.gltf");
  EXPECT_FALSE(attributes["manylight.renderTimeMs"].empty());
  EXPECT_GT(imageMean(image), 0.05);
  EXPECT_GT(std::filesystem::file_size(dir + "/out.png"), 100u);

  nlohmann::json stats = nlohmann::json::parse(std::ifstream(dir + "/stats.json"));
  EXPECT_FALSE(stats["device"]["name"].get<std::string>().empty());
  EXPECT_FALSE(stats["device"]["driver_name"].get<std::string>().empty());
  EXPECT_EQ(stats["scene"]["triangles"], 36);
  EXPECT_EQ(stats["scene"]["lights"]["emissive_triangles"], 2);
  EXPECT_EQ(stats["settings"]["method"], "pt");
  EXPECT_EQ(stats["samples"], 4 * 40 * 30);
  EXPECT_EQ(stats["non_finite_samples"], 0);
  EXPECT_GT(stats["peak_device_memory_bytes"].get<double>(), 40 * 30 * 16);
  EXPECT_GT(stats["wall_ms"].get<double>(), 0);
  std::set<std::string> passNames;
  for (const auto& pass : stats["passes"]) {
    passNames.insert(pass["name"].get<std::string>());
    EXPECT_GT(pass["gpu_ms"].get<double>(), 0) << pass["name"];
  }
  EXPECT_EQ(passNames, (std::set<std::string>{"trace_paths", "resolve_image"}));
}

// No --method: the automatic plan, printed with its reasons; the files name the method it chose, and the
// stats the pipelines' variant.
TEST(Cli, DefaultRenderFollowsTheAutomaticPlanAndSaysWhy) {
  std::string dir = tempDir("cli-auto");
  CliRun r = manylight("render " + kCornell + " --lights 64 --pilot-lights 128 --width 16 --height 16 --validate -o " +
                       dir + "/auto.exr --stats " + dir + "/stats.json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("light model: point lights, clamped, because 0 of 4 materials are glossy"), std::string::npos)
      << r.output;
  nlohmann::json stats = nlohmann::json::parse(std::ifstream(dir + "/stats.json"));
  const std::string method = stats["settings"]["method"];  // the path tracer or VPLs: the pilot decides
  EXPECT_TRUE(method == "pt" || method == "vpl") << method;
  std::map<std::string, std::string> attributes;
  readExr(dir + "/auto.exr", &attributes);
  EXPECT_EQ(attributes["manylight.method"], method);
  const std::string plan = stats["settings"]["auto"]["plan"];
  EXPECT_EQ(plan.rfind("--method " + method, 0), 0u) << plan;
  EXPECT_NE(r.output.find("render options: " + plan + "\n"), std::string::npos) << r.output;
  EXPECT_EQ(stats["passes"][0]["name"], "auto_pilot");
  EXPECT_EQ(stats["scene"]["shader_features"], "triangle lights");
  size_t specialised = 0;
  for (const auto& p : stats["pipeline_compiles"]) {
    if (p["pass"] == "resolve_image") continue;  // reads no scene
    EXPECT_EQ(p["variant"]["scene_features"], "triangle lights") << p;
    specialised++;
  }
  EXPECT_GE(specialised, 4u);  // the pilot's: trace_primary, generate_vpls, render_shadow_maps, gather_vpls, trace_paths

  CliRun explain = manylight("explain " + kCornell + " --pilot-lights 0");  // the scene file alone, no device
  ASSERT_EQ(explain.exitCode, 0) << explain.output;
  EXPECT_NE(explain.output.find("compensation: none, because clamping's loss was not measured"), std::string::npos)
      << explain.output;
  EXPECT_NE(explain.output.find("camera: at "), std::string::npos) << explain.output;
  CliRun placed = manylight("explain " + kCornell + " --pilot-lights 0 --look-from 0.25,1,5 --look-at 0.25,1,0 --fov 30");
  ASSERT_EQ(placed.exitCode, 0) << placed.output;
  EXPECT_NE(placed.output.find("camera: at 0.25,1,5 looking along 0,0,-1, up 0,1,0, vertical field of view 30 degrees"),
            std::string::npos) << placed.output;
  CliRun piloted = manylight("explain " + scenePath("kitchen.gltf") + " --pilot-lights 256 --validate");
  ASSERT_EQ(piloted.exitCode, 0) << piloted.output;
  EXPECT_NE(piloted.output.find("pilot: "), std::string::npos) << piloted.output;
  // The analysis gives the glossy kitchen spherical lights; the check then weighs them against the others.
  EXPECT_NE(piloted.output.find("light model: spherical lights"), std::string::npos) << piloted.output;
  EXPECT_NE(piloted.output.find("\n  * --method "), std::string::npos) << piloted.output;
}

// What is said not to apply is what the render did not read: spherical lights read the caustics' and
// the near mirrors' settings and run with them (before, both were called "ignored" and both ran), and
// read no compensation, which is named.
TEST(Cli, OptionsThatApplyAreNotCalledIgnored) {
  const std::string dir = tempDir("cli-applies");
  CliRun r = manylight("render " + kCornerLight + " --method vsl --caustics vpls --near-mirrors gather --lights 64 "
                       "--width 8 --height 8 -o " + dir + "/vsl.exr --stats " + dir + "/stats.json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.find("does not apply"), std::string::npos) << r.output;
  nlohmann::json stats = nlohmann::json::parse(std::ifstream(dir + "/stats.json"));
  EXPECT_EQ(stats["settings"]["caustics"], "vpls");
  EXPECT_EQ(stats["settings"]["near_mirrors"], "gather");
  EXPECT_EQ(stats["method_stats"]["caustics"]["light_traced"], false);
  EXPECT_NE(r.output.find("render options: --method vsl "), std::string::npos) << r.output;
  expectExit("render " + kCornerLight + " --method vsl --compensate --lights 64 --width 8 --height 8 -o " + dir + "/c.exr", 0,
             "--compensate does not apply to --method vsl; ignored");
  expectExit("render " + kCornell + " --method pt --spp 2 --lights 64 --width 8 --height 8 -o " + dir + "/pt.exr", 0,
             "--lights does not apply to --method pt; ignored");
}

// The automatic plan with the user's --spp: what is printed is what runs. The plan's settings, the user's
// options over them, are the "render options" printed, the stats' and the EXR header's (before, the
// plan printed "--method pt --spp 946" and rendered the user's 4).
TEST(Cli, ThePrintedPlanIsTheRenderThatRuns) {
  const std::string dir = tempDir("cli-printed-plan");
  CliRun r = manylight("render " + kCornell + " --spp 4 --iterations 1 --lights 64 --pilot-lights 128 --width 16 --height 16 -o " + dir +
                       "/auto.exr --stats " + dir + "/stats.json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  nlohmann::json stats = nlohmann::json::parse(std::ifstream(dir + "/stats.json"));
  EXPECT_EQ(stats["settings"]["spp"], 4);
  const std::string plan = stats["settings"]["auto"]["plan"];
  EXPECT_NE(plan.find(" --spp 4"), std::string::npos) << plan;
  EXPECT_NE(r.output.find("render options: " + plan + "\n"), std::string::npos) << r.output;
  std::map<std::string, std::string> attributes;
  readExr(dir + "/auto.exr", &attributes);
  EXPECT_EQ(attributes["manylight.spp"], "4");
  EXPECT_EQ(nlohmann::json::parse(attributes["manylight.settings"])["spp"], 4);
}

TEST(Cli, VplRenderReportsItsMethodStats) {
  std::string dir = tempDir("cli-vpl");
  CliRun r = manylight("render " + kCornell + " --method vpl --lights 64 --width 16 --height 16 --validate -o " + dir +
                       "/vpl.exr --stats " + dir + "/stats.json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  nlohmann::json stats = nlohmann::json::parse(std::ifstream(dir + "/stats.json"));
  EXPECT_EQ(stats["settings"]["method"], "vpl");
  EXPECT_GE(stats["method_stats"]["vpl_count"].get<int>(), 64);
  EXPECT_GT(stats["method_stats"]["light_paths"].get<int>(), 0);
  EXPECT_TRUE(stats["method_stats"].contains("energy_removed_relative"));
  std::set<std::string> passNames;
  for (const auto& pass : stats["passes"]) passNames.insert(pass["name"].get<std::string>());
  // Shadow rays by default: no shadow-map pass.
  EXPECT_EQ(passNames, (std::set<std::string>{"trace_primary", "generate_vpls", "gather_vpls", "resolve_image"}));
  CliRun badClamp = manylight("render " + kCornell + " --method vpl --clamp -3 -o x.exr");
  EXPECT_EQ(badClamp.exitCode, 2);
  EXPECT_NE(badClamp.output.find("--clamp"), std::string::npos) << badClamp.output;
}

// Two 8-spp path-traced renders with other seeds merge into one 16-spp estimate: the sample-weighted
// mean, pixel for pixel, as far from a converged reference as a 16-spp render; inputs that are not
// estimates of the same image are refused with the file and what differs.
TEST(Cli, MergeCombinesIndependentRendersAndRefusesOthers) {
  const std::string dir = tempDir("cli-merge");
  auto render = [&](const std::string& name, const std::string& args) {
    CliRun r = manylight("render " + kCornell + " --method pt --width 24 --height 24 -o " + dir + "/" + name + ".exr " + args);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return dir + "/" + name + ".exr";
  };
  const std::string a = render("a", "--spp 8 --seed 1"), b = render("b", "--spp 8 --seed 2");
  const std::string c = render("c", "--spp 16 --seed 3"), reference = render("ref", "--spp 1024 --seed 4");
  CliRun merged = manylight("merge " + a + " " + b + " -o " + dir + "/ab.exr");
  ASSERT_EQ(merged.exitCode, 0) << merged.output;
  std::map<std::string, std::string> header;
  Image ab = readExr(dir + "/ab.exr", &header), ia = readExr(a), ib = readExr(b), ic = readExr(c), ref = readExr(reference);
  EXPECT_EQ(header["manylight.spp"], "16");
  EXPECT_EQ(header["manylight.merged"], "2");
  EXPECT_EQ(nlohmann::json::parse(header["manylight.settings"])["seed"], nlohmann::json::parse("[1, 2]"));
  for (size_t i = 0; i < ab.pixels.size(); i += 37)
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(ab.pixels[i][ch], 0.5f * (ia.pixels[i][ch] + ib.pixels[i][ch]), 1e-5f);
  const double mergedError = compareImages(ab, ref).relMse, fullError = compareImages(ic, ref).relMse;
  EXPECT_LT(mergedError, 1.5 * fullError);
  EXPECT_GT(mergedError, fullError / 1.5);
  EXPECT_LT(mergedError, 0.75 * compareImages(ia, ref).relMse);  // half the samples: about twice the error

  // An unequal pair weights by samples.
  CliRun weighted = manylight("merge " + a + " " + c + " -o " + dir + "/ac.exr");
  ASSERT_EQ(weighted.exitCode, 0) << weighted.output;
  Image ac = readExr(dir + "/ac.exr");
  EXPECT_NEAR(ac.pixels[300].x, (8 * ia.pixels[300].x + 16 * ic.pixels[300].x) / 24, 1e-5f);

  const std::string small = dir + "/small.exr";
  ASSERT_EQ(manylight("render " + kCornell + " --method pt --spp 8 --seed 5 --width 16 --height 24 -o " + small).exitCode, 0);
  const std::string otherDepth = render("depth", "--spp 8 --seed 6 --max-depth 2");
  expectExit("merge " + a + " " + small + " -o " + dir + "/x.exr", 2, "is of a 16x24 frame, not the size of");
  expectExit("merge " + a + " " + otherDepth + " -o " + dir + "/x.exr", 2, "has max_depth 2, not the 0 of");
  expectExit("merge " + a + " " + a + " -o " + dir + "/x.exr", 2, "has seed 1 at pixel 0,0, as an earlier input");
  expectExit("merge " + a + " -o " + dir + "/x.exr", 2, "at least two renders");
  CliRun otherScene = manylight("render " + kColoredCorner + " --method pt --spp 8 --width 24 --height 24 -o " + dir + "/corner.exr");
  ASSERT_EQ(otherScene.exitCode, 0) << otherScene.output;
  expectExit("merge " + a + " " + dir + "/corner.exr -o " + dir + "/x.exr", 2, "has manylight.scene 'colored-corner.gltf'");
}

// Windows of the frame (--crop) of two seeds merge into exactly the image the merge of the two seeds'
// whole-frame renders gives (the path tracer's windows are its pixels, bit for bit). A seed whose windows
// leave a gap, windows that overlap, a window of another frame and a damaged file are refused, naming
// the pixels or the file.
TEST(Cli, MergeAssemblesWindowsOfSeedsAndRefusesGapsOverlapsAndDamagedParts) {
  const std::string dir = tempDir("cli-merge-windows");
  auto render = [&](const std::string& name, const std::string& args) {
    CliRun r = manylight("render " + kCornell + " --method pt --spp 4 --height 16 -o " + dir + "/" + name + ".exr " + args);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return dir + "/" + name + ".exr";
  };
  const std::string whole1 = render("whole1", "--width 24 --seed 1"), whole2 = render("whole2", "--width 24 --seed 2");
  const std::string left1 = render("left1", "--width 24 --seed 1 --crop 0,0,10,16");
  const std::string right1 = render("right1", "--width 24 --seed 1 --crop 10,0,24,16");
  const std::string top2 = render("top2", "--width 24 --seed 2 --crop 0,0,24,3");
  const std::string bottom2 = render("bottom2", "--width 24 --seed 2 --crop 0,3,24,16");
  ASSERT_EQ(manylight("merge " + whole1 + " " + whole2 + " -o " + dir + "/wholes.exr").exitCode, 0);
  CliRun windows = manylight("merge " + left1 + " " + top2 + " " + right1 + " " + bottom2 + " -o " + dir + "/windows.exr");
  ASSERT_EQ(windows.exitCode, 0) << windows.output;
  std::map<std::string, std::string> header;
  const Image merged = readExr(dir + "/windows.exr", &header), wholes = readExr(dir + "/wholes.exr");
  ASSERT_EQ(merged.width, 24u);
  ASSERT_EQ(merged.height, 16u);
  EXPECT_EQ(rmse(merged, wholes), 0.0);
  EXPECT_GT(imageMean(merged), 0.0);
  EXPECT_EQ(header["manylight.spp"], "8");
  EXPECT_EQ(header["manylight.merged"], "4");
  const nlohmann::json settings = nlohmann::json::parse(header["manylight.settings"]);
  EXPECT_EQ(settings["seed"], nlohmann::json::parse("[1, 2]"));
  EXPECT_TRUE(settings["crop"].is_null());

  const std::string x = " -o " + dir + "/x.exr";
  expectExit("merge " + left1 + " " + right1 + " " + top2 + x, 2,
             "the renders of seed 2 leave 312 of the frame's pixels uncovered, within --crop 0,3,24,16 (the first: pixel 0,3)");
  const std::string middle1 = render("middle1", "--width 24 --seed 1 --crop 8,0,12,16");
  expectExit("merge " + left1 + " " + right1 + " " + middle1 + x, 2, "middle1.exr has seed 1 at pixel 8,0, as an earlier input");
  const std::string narrow = render("narrow", "--width 20 --seed 3 --crop 0,0,10,16");
  expectExit("merge " + left1 + " " + narrow + x, 2, "is of a 20x16 frame, not the size of");
  const std::string truncated = dir + "/truncated.exr";
  std::filesystem::copy_file(right1, truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(right1) / 2);
  CliRun damaged = manylight("merge " + left1 + " " + truncated + x);
  EXPECT_NE(damaged.exitCode, 0);
  EXPECT_NE(damaged.output.find(truncated + ": cannot read EXR"), std::string::npos) << damaged.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.exr"));
}

// compare --bias-variance on three path-traced seeds against a 64x richer reference: an unbiased
// estimator, so its squared bias is a small share of one render's expected relMSE, which is close to
// the renders' own; fewer than two renders are refused.
TEST(Cli, CompareBiasAndVarianceOfRendersOfOtherSeeds) {
  const std::string dir = tempDir("cli-bias-variance");
  std::string files;
  for (const char* seed : {"1", "2", "3", "9"}) {
    const std::string spp = std::string(seed) == "9" ? "256" : "4";
    ASSERT_EQ(manylight("render " + kCornell + " --method pt --width 16 --height 16 --spp " + spp + " --seed " + seed + " -o " +
                        dir + "/" + seed + ".exr").exitCode, 0);
    files += " " + dir + "/" + seed + ".exr";
  }
  CliRun r = manylight("compare --bias-variance --json" + files);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["renders"], 3);
  const double one = compareImages(readExr(dir + "/1.exr"), readExr(dir + "/9.exr")).relMse;
  EXPECT_GT(j["variance"].get<double>(), 0.5 * one);
  EXPECT_LT(std::abs(j["squared_bias"].get<double>()), 0.15 * j["expected_rel_mse"].get<double>()) << r.output;
  expectExit("compare --bias-variance " + dir + "/1.exr " + dir + "/9.exr", 2, "two or more renders and the reference last");
}

// Files are written under a temporary name and renamed once whole: a render killed before it finishes
// leaves nothing at its output path, and a write that fails part-way leaves neither a part-written file
// nor its temporary.
TEST(Cli, AKilledRenderOrAFailedWriteLeavesNoFileAtTheOutputPath) {
  const std::string dir = tempDir("cli-killed");
  const std::string out = dir + "/out.exr";
  // A render of hours, killed after two seconds.
  const int status = std::system(("timeout -s KILL 2 " + std::string(MANYLIGHT_BINARY) + " render " + kCornell +
                                  " --method pt --spp 1000000 --width 64 --height 64 -o " + out + " --png " + dir +
                                  "/out.png > " + dir + "/log.txt 2>&1").c_str());
  EXPECT_NE(status, 0);
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.png"));

  const std::string file = dir + "/failed.exr";
  EXPECT_THROW(writeThroughTemporary(file,
                                     [](const std::string& partial) {
                                       std::ofstream(partial) << "half of a file";
                                       throw std::runtime_error("disk full");
                                     }),
               std::runtime_error);
  size_t left = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) left += entry.path().filename() != "log.txt";
  EXPECT_EQ(left, 0u);
}

// Progressive renders of other lengths (as a time budget gives on machines of other speeds) merge, weighted
// by their samples, and the merged header's error estimate is theirs combined: sum of w^2 e.
TEST(Cli, MergeCombinesProgressiveRendersOfOtherLengthsAndTheirErrorEstimates) {
  const std::string dir = tempDir("cli-merge-progressive");
  auto render = [&](const std::string& name, const std::string& args) {
    CliRun r = manylight("render " + kCornell + " --method pt --spp 2 --width 24 --height 24 -o " + dir + "/" + name + ".exr " + args);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    std::map<std::string, std::string> header;
    readExr(dir + "/" + name + ".exr", &header);
    EXPECT_TRUE(header.count("manylight.estimatedRelMse")) << name;
    return std::make_pair(dir + "/" + name + ".exr", std::atof(header["manylight.estimatedRelMse"].c_str()));
  };
  const auto [a, ea] = render("a", "--iterations 4 --seed 1");
  const auto [b, eb] = render("b", "--iterations 8 --seed 2");
  CliRun merged = manylight("merge " + a + " " + b + " -o " + dir + "/ab.exr");
  ASSERT_EQ(merged.exitCode, 0) << merged.output;
  std::map<std::string, std::string> header;
  readExr(dir + "/ab.exr", &header);
  EXPECT_EQ(header["manylight.spp"], "24");
  EXPECT_GT(ea, 0);
  EXPECT_NEAR(std::atof(header["manylight.estimatedRelMse"].c_str()), ea / 9 + eb * 4 / 9, 1e-4 * (ea + eb));
}

// A render's layers (the compensation term of compensated VPLs) are merged as its image is; inputs with
// other layers are refused.
TEST(Cli, MergeAveragesTheLayersToo) {
  const std::string dir = tempDir("cli-merge-layers");
  auto render = [&](const std::string& name, const std::string& args) {
    CliRun r = manylight("render " + kCornell + " --method vpl --lights 64 --width 16 --height 16 -o " + dir + "/" +
                         name + ".exr " + args);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return dir + "/" + name + ".exr";
  };
  const std::string a = render("a", "--compensate --seed 1"), b = render("b", "--compensate --seed 2");
  ASSERT_EQ(manylight("merge " + a + " " + b + " -o " + dir + "/ab.exr").exitCode, 0);
  std::map<std::string, Image> la, lb, lab;
  readExr(a, nullptr, &la);
  readExr(b, nullptr, &lb);
  readExr(dir + "/ab.exr", nullptr, &lab);
  ASSERT_EQ(lab.count("compensation"), 1u);
  const Image &ca = la["compensation"], &cb = lb["compensation"], &cab = lab["compensation"];
  double sum = 0;
  for (size_t i = 0; i < cab.pixels.size(); ++i)
    for (int ch = 0; ch < 3; ++ch) {
      EXPECT_NEAR(cab.pixels[i][ch], 0.5f * (ca.pixels[i][ch] + cb.pixels[i][ch]), 1e-5f);
      sum += cab.pixels[i][ch];
    }
  EXPECT_GT(sum, 0) << "the compensation layer must hold light";
  expectExit("merge " + a + " " + render("plain", "--seed 3") + " -o " + dir + "/x.exr", 2, "has no layer 'compensation', unlike");
}

// `reference` writes its estimated error into its header; compare warns when a reference that noisy is
// used to measure an error as small as its own, and not for a larger one.
TEST(Cli, ReferenceRecordsItsOwnErrorAndCompareWarnsWhenItIsNotWellBelow) {
  const std::string dir = tempDir("cli-reference");
  // An iteration count, not a time: the same reference however busy the machine (with --time 2 a slow
  // sanitizer run once managed one iteration, no estimate at all).
  CliRun r = manylight("reference " + kCornell + " -o " + dir + "/ref.exr --iterations 40 --width 16 --height 16 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::map<std::string, std::string> header;
  readExr(dir + "/ref.exr", &header);
  const double own = std::atof(header["manylight.estimatedRelMse"].c_str());
  EXPECT_GT(own, 0.0);
  EXPECT_LT(own, 0.05);
  nlohmann::json settings = nlohmann::json::parse(header["manylight.settings"]);
  EXPECT_EQ(settings["candidates"].size(), 2u);  // the path tracer and compensated VPLs tried
  EXPECT_EQ(settings["iterations"].get<int>(), 40);
  EXPECT_EQ(settings["seed"], 1);  // references of other seeds are independent: merge combines them
  CliRun noisy = manylight("render " + kCornell + " --method pt --spp 1 --width 16 --height 16 -o " + dir + "/one.exr");
  ASSERT_EQ(noisy.exitCode, 0) << noisy.output;
  CliRun far = manylight("compare " + dir + "/one.exr " + dir + "/ref.exr");
  EXPECT_EQ(far.output.find("not well below"), std::string::npos) << far.output;
  CliRun self = manylight("compare " + dir + "/ref.exr " + dir + "/ref.exr");
  EXPECT_NE(self.output.find("the reference's own estimated relMSE"), std::string::npos) << self.output;
}

TEST(Cli, CompareReportsKnownDifferences) {
  std::string dir = tempDir("cli-compare");
  Image a{2, 1, {glm::vec4(1, 1, 1, 1), glm::vec4(1, 1, 1, 1)}}, b{2, 1, {glm::vec4(1, 1, 1, 1), glm::vec4(3, 1, 1, 1)}};
  writeExr(dir + "/a.exr", a, {});
  writeExr(dir + "/b.exr", b, {});
  CliRun r = manylight("compare " + dir + "/a.exr " + dir + "/b.exr --json --heatmap " + dir + "/heat.png");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_NEAR(j["rmse"].get<double>(), std::sqrt(4.0 / 6.0), 1e-6);
  EXPECT_NEAR(j["max_abs_difference"].get<double>(), 2.0, 1e-6);
  EXPECT_EQ(j["max_abs_difference_pixel"][0], 1);
  EXPECT_NEAR(j["mean_ratio"][0].get<double>(), 0.5, 1e-6);
  EXPECT_GT(std::filesystem::file_size(dir + "/heat.png"), 50u);
  EXPECT_FALSE(j.contains("flip"));  // only asked for

  // FLIP of uniform images (compare_test has it by hand): black against white 0.9674, an image against itself 0.
  writeExr(dir + "/black.exr", Image{4, 4, std::vector<glm::vec4>(16, glm::vec4(0, 0, 0, 1))}, {});
  writeExr(dir + "/white.exr", Image{4, 4, std::vector<glm::vec4>(16, glm::vec4(4, 4, 4, 1))}, {});
  CliRun flip = manylight("compare " + dir + "/black.exr " + dir + "/white.exr --metric flip --json");
  ASSERT_EQ(flip.exitCode, 0) << flip.output;
  EXPECT_NEAR(nlohmann::json::parse(flip.output)["flip"].get<double>(), 0.9674, 2e-4);
  CliRun same = manylight("compare " + dir + "/white.exr " + dir + "/white.exr --metric flip");
  EXPECT_NE(same.output.find("FLIP 0.0000"), std::string::npos) << same.output;
  expectExit("compare " + dir + "/a.exr " + dir + "/b.exr --metric ssim", 2, "--metric");
}

// The sweep on a tiny image: a budget of 0 stops every curve after its first setting, so there is one
// row per curve (pt, vpl clamp=auto, vpl clamp=off, vpl compensated), each with finite numbers, and the
// plots exist. (A budget of 1 ms did not: a 1-spp 8x8 path-traced render once took 0.96 ms.)
TEST(Cli, SweepWritesResultsAndPlots) {
  // A quote and a space in --out: the plot script is run without a shell, so they are just characters.
  std::string dir = tempDir("cli-sweep it's");
  CliRun r = manylight("sweep " + kCornell + " --out \"" + dir + "\" --width 8 --height 8 --budget 0 --reference-spp 8 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("no --reference given"), std::string::npos) << "it must say it renders a reference";
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(dir + "/results.json"));
  ASSERT_EQ(doc["results"].size(), 4u);
  std::ifstream csv(dir + "/results.csv");
  std::string header, line;
  std::getline(csv, header);
  size_t rows = 0;
  while (std::getline(csv, line)) {
    rows++;
    std::stringstream cells(line);
    std::string cell;
    for (int column = 0; std::getline(cells, cell, ','); ++column) {
      if (column < 3) continue;  // curve, label, args
      double v = std::stod(cell);
      EXPECT_TRUE(std::isfinite(v)) << "row " << rows << " column " << column << ": " << cell;
    }
  }
  EXPECT_EQ(rows, 4u);
  EXPECT_NE(header.find("gpu_ms_gather_vpls"), std::string::npos) << header;
  for (const char* plot : {"/sweep.png", "/sweep.svg", "/reference.exr"})
    EXPECT_GT(std::filesystem::file_size(dir + plot), 100u) << plot;
}

// A sweep keeps what it measured: --resume renders only the settings its results.json lacks, refuses
// another sweep's folder, and Ctrl-C leaves the rows measured so far (and their plot), exit 130.
TEST(Cli, SweepResumesFromTheRowsItWroteAndKeepsThemWhenInterrupted) {
  const std::string dir = tempDir("cli-sweep-resume");
  const std::string sweep = "sweep " + kCornell + " --out " + dir + " --methods pt --width 8 --height 8 --budget 1e6 --reference-spp 8";
  CliRun first = manylight(sweep + " --validate");
  ASSERT_EQ(first.exitCode, 0) << first.output;
  nlohmann::json all = nlohmann::json::parse(std::ifstream(dir + "/results.json"));
  ASSERT_EQ(all["results"].size(), 13u);  // 1 to 4096 spp
  // Drop the last two rows, as an interrupted sweep would have left them: --resume renders those two only.
  nlohmann::json partial = all;
  partial["results"].erase(partial["results"].end() - 2, partial["results"].end());
  std::ofstream(dir + "/results.json") << partial.dump();
  CliRun resumed = manylight(sweep + " --resume --validate");
  ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
  size_t kept = 0;
  for (size_t at = 0; (at = resumed.output.find("(measured before)", at)) != std::string::npos; ++at) kept++;
  EXPECT_EQ(kept, 11u) << resumed.output;
  EXPECT_EQ(resumed.output.find("rendering one with the path tracer"), std::string::npos) << "the reference is reused";
  nlohmann::json after = nlohmann::json::parse(std::ifstream(dir + "/results.json"));
  ASSERT_EQ(after["results"].size(), 13u);
  EXPECT_EQ(after["results"][3]["wall_ms"], all["results"][3]["wall_ms"]);  // kept, not rendered again
  expectExit("sweep " + kCornell + " --out " + dir + " --methods pt --width 16 --height 8 --resume", 2, "another size");

  // Interrupted at its first slow setting (4096 spp at 64x64 takes seconds): exit 130, the rows before kept.
  const std::string big = tempDir("cli-sweep-interrupt");
  CliRun interrupted = manylight("sweep " + kCornell + " --out " + big +
                                 " --methods pt --width 64 --height 64 --budget 1e6 --reference-spp 8 > " + big +
                                 "/sweep.log 2>&1 & pid=$!; "
                                 "while [ ! -s " + big + "/results.json ]; do sleep 0.1; done; sleep 0.5; kill -INT $pid; wait $pid; exit $?");
  EXPECT_EQ(interrupted.exitCode, 130) << interrupted.output;
  std::ifstream logFile(big + "/sweep.log");
  const std::string log((std::istreambuf_iterator<char>(logFile)), {});
  EXPECT_NE(log.find("interrupted"), std::string::npos) << log;
  nlohmann::json kept2 = nlohmann::json::parse(std::ifstream(big + "/results.json"));
  EXPECT_GE(kept2["results"].size(), 1u);
  EXPECT_LT(kept2["results"].size(), 13u);
  EXPECT_GT(std::filesystem::file_size(big + "/sweep.png"), 100u);
}

// --progressive: one run per method, its first setting iterated, a row at growing times. What a time
// budget guarantees at any speed: rows 1.25x apart in time but the last (the run's last iteration, always
// written), at least two rows where the run had two iterations, and the last row at the budget.
TEST(Cli, SweepProgressiveCurveIsOneRunSampledAtGrowingTimes) {
  const std::string dir = tempDir("cli-sweep-progressive");
  CliRun r = manylight("sweep " + kCornell + " --out " + dir +
                       " --methods pt --width 8 --height 8 --budget 0 --reference-spp 64 --progressive 0.5 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(dir + "/results.json"));
  std::vector<nlohmann::json> curve;
  for (const auto& row : doc["results"])
    if (row["curve"] == "pt progressive") curve.push_back(row);
  ASSERT_FALSE(curve.empty());
  const int iterations = curve.back()["iterations"].get<int>();
  EXPECT_GE(curve.size(), std::min<size_t>(2, size_t(iterations)));
  EXPECT_GE(curve.back()["wall_ms"].get<double>(), 500.0);
  for (size_t i = 1; i < curve.size(); ++i) {
    const double spacing = i + 1 < curve.size() ? 1.2 : 1.0;
    EXPECT_GT(curve[i]["wall_ms"].get<double>(), spacing * curve[i - 1]["wall_ms"].get<double>());
    EXPECT_GT(curve[i]["iterations"].get<int>(), curve[i - 1]["iterations"].get<int>());
  }
  // Many more iterations at the end than at the start: a lower error (1 / iterations, here >= 8x fewer).
  if (iterations >= 8 * curve.front()["iterations"].get<int>()) {
    EXPECT_LT(curve.back()["rel_mse"].get<double>(), curve.front()["rel_mse"].get<double>());
  }
}

TEST(Cli, BenchTinyNamesTheDeviceAndHasAMedianForEveryPass) {
  std::string dir = tempDir("cli-bench");
  CliRun r = manylight("bench --suite tiny --repeat 2 --warmup 1 --validate --json " + dir + "/bench.json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir + "/bench.json"));
  EXPECT_FALSE(j["device"]["name"].get<std::string>().empty());
  for (const char* key : {"vendor_id", "device_id", "driver_id", "driver_name", "driver_info", "driver_version",
                          "api_version", "device_uuid", "driver_uuid"})
    EXPECT_TRUE(j["device"].contains(key)) << key;
  EXPECT_FALSE(j["build"]["commit"].get<std::string>().empty());
  size_t tinyCases = 0;  // one a method
  for (const MethodBenchCase& c : methodBenchCases()) tinyCases += c.suite == "tiny";
  ASSERT_EQ(tinyCases, methodNames().size());
  ASSERT_EQ(j["cases"].size(), tinyCases);
  for (const auto& c : j["cases"]) {
    EXPECT_EQ(c["scene_hash"], hashFile(scenePath(c["scene"].get<std::string>()))) << c["name"];
    EXPECT_GT(c["passes"].size(), 1u) << c["name"];
    for (const auto& p : c["passes"]) {
      EXPECT_GT(p["median_ms"].get<double>(), 0.0) << c["name"] << " " << p["name"];
      EXPECT_LE(p["min_ms"].get<double>(), p["median_ms"].get<double>());
      EXPECT_LE(p["median_ms"].get<double>(), p["max_ms"].get<double>());
      if (p.contains("per_second")) {  // the rate is the work over the median time
        EXPECT_NEAR(p["per_second"].get<double>() * p["median_ms"].get<double>() * 1e-3,
                    p["work"]["count"].get<double>(), 1e-6 * p["work"]["count"].get<double>());
      }
    }
  }
  // The rates of the passes whose work the settings give: samples, (pixel, VPL) pairs, shadow-map texels.
  auto pass = [&](const std::string& caseName, const std::string& passName) {
    for (const auto& c : j["cases"])
      if (c["name"] == caseName)
        for (const auto& p : c["passes"])
          if (p["name"] == passName) return p;
    return nlohmann::json();
  };
  nlohmann::json gather = pass("cornell-vpl", "gather_vpls"), paths = pass("cornell-pt", "trace_paths");
  ASSERT_TRUE(gather.contains("work")) << j.dump();
  EXPECT_EQ(gather["work"]["unit"], "pairs");
  ASSERT_TRUE(paths.contains("work")) << j.dump();
  EXPECT_EQ(paths["work"]["unit"], "samples");
  EXPECT_EQ(pass("cornell-vpl", "render_shadow_maps")["work"]["unit"], "texels");
  EXPECT_GT(j["fma_peak_gflops"].get<double>(), 0.1);
  // The passes that trace rays or evaluate pairs count their operations (a counting run): each share of
  // the FMA peak is those operations over the median time, and no pass exceeds the peak.
  for (auto [caseName, passName] : {std::pair{"cornell-pt", "trace_paths"}, {"cornell-vpl", "gather_vpls"},
                                    {"cornell-vpl", "render_shadow_maps"}, {"cornell-vpl", "trace_primary"}}) {
    nlohmann::json p = pass(caseName, passName);
    ASSERT_TRUE(p.contains("fma_share")) << caseName << " " << passName;
    EXPECT_GT(p["fma_share"].get<double>(), 0.0);
    EXPECT_LT(p["fma_share"].get<double>(), 1.0);
    EXPECT_NEAR(p["fma_share"].get<double>(),
                p["counted_flops"].get<double>() / (p["median_ms"].get<double>() * 1e-3 * j["fma_peak_gflops"].get<double>() * 1e9),
                1e-9);
  }
  EXPECT_FALSE(pass("cornell-pt", "resolve_image").contains("fma_share")) << "it counts nothing";
  EXPECT_NE(r.output.find("| cornell-vpl | gather_vpls |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" pairs/s |"), std::string::npos) << r.output;
}

// tools/make_fuzz_corpus.py's malformed files (offsets, counts, strides, indices, URIs, node graphs, huge
// numbers, wrong types): each one exits 2 with a message naming the file and the element its manifest
// gives, as a JSON pointer; the legal ones render.
TEST(Cli, EveryMalformedFileExitsTwoNamingTheFileAndTheElement) {
  std::string dir = tempDir("cli-malformed");
  std::string make = std::string("python3 ") + MANYLIGHT_SOURCE_DIR + "/tools/make_fuzz_corpus.py " + dir + " > /dev/null";
  ASSERT_EQ(std::system(make.c_str()), 0) << make;
  nlohmann::json manifest = nlohmann::json::parse(std::ifstream(dir + "/manifest.json"));
  ASSERT_GT(manifest.size(), 100u);
  size_t refused = 0;
  for (auto& [name, pointer] : manifest.items()) {
    std::string file = dir + "/" + name;
    CliRun r = manylight("render " + file + " -o " + dir + "/out.exr --spp 1 --width 8 --height 8");
    if (pointer.is_null()) {
      EXPECT_EQ(r.exitCode, 0) << name << " is legal: " << r.output;
      continue;
    }
    ++refused;
    EXPECT_EQ(r.exitCode, 2) << name << ": " << r.output;
    // "scene error: FILE: POINTER: what is wrong"
    size_t at = r.output.find(file + ": ");
    ASSERT_NE(at, std::string::npos) << name << ": the message does not name the file: " << r.output;
    std::string rest = r.output.substr(at + file.size() + 2);
    std::string named = rest.substr(0, rest.find(": "));
    std::string expected = pointer.get<std::string>();
    // "" in the manifest: a file-level problem (not JSON, no nodes), with or without a pointer.
    EXPECT_TRUE(expected.empty() || named == expected || named.rfind(expected + "/", 0) == 0)
        << name << ": names '" << named << "', expected '" << expected << "': " << r.output;
  }
  EXPECT_GT(refused, 100u);
}

// The scene hash a benchmark records names the file's bytes: equal for a copy, different for a file one
// byte apart, and no hash at all for a file that cannot be read.
TEST(Cli, SceneHashNamesTheBytes) {
  std::string dir = tempDir("cli-hash");
  std::filesystem::copy_file(kCornell, dir + "/copy.gltf");
  EXPECT_EQ(hashFile(dir + "/copy.gltf"), hashFile(kCornell));
  std::ofstream(dir + "/copy.gltf", std::ios::app) << " ";
  EXPECT_NE(hashFile(dir + "/copy.gltf"), hashFile(kCornell));
  EXPECT_THROW(hashFile(dir + "/missing.gltf"), std::runtime_error);
}

TEST(Cli, DevicesListsLavapipe) {
  CliRun r = manylight("devices");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.output.find("llvmpipe"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("largest buffer 2048 MiB"), std::string::npos) << r.output;
  CliRun wrong = manylight("render " + kCornell + " -o x.exr --device no-such-gpu");
  EXPECT_NE(wrong.exitCode, 0);
  EXPECT_NE(wrong.output.find("does not match --device no-such-gpu"), std::string::npos) << wrong.output;
}

}  // namespace
}  // namespace manylight::test
