// The commands that measure: sweep, reference, bench, compare, merge, raybench and devices, each with the
// options it declares.
#include <csignal>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/command_line.h"
#include "app/commands.h"
#include "eval/bench.h"
#include "eval/fma_peak.h"
#include "eval/merge.h"
#include "eval/ray_queries.h"
#include "eval/reference.h"
#include "eval/stats.h"
#include "eval/sweep.h"
#include "gpu/subprocess.h"
#include "render/image.h"
#include "render/flip.h"
#include "render/image_compare.h"
#include "render/progressive.h"
#include "render/pt/path_tracer.h"
#include "scene/gpu_scene.h"

namespace manylight {
namespace {

FrameSettings frameOfSize(uint32_t width, uint32_t height) {
  FrameSettings f;
  f.width = width;
  f.height = height;
  return f;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) items.push_back(item);
  return items;
}

// ---- sweep ----------------------------------------------------------------------------------------

struct SweepCommand {
  static constexpr const char* kGroup = "sweep";
  std::string out;
  std::optional<std::string> reference;
  uint32_t referenceSpp = 1024;
  std::string methods = "pt,vpl,vpl-compensated";
  double budgetSeconds = 60;
  bool resume = false;
  std::optional<double> progressiveSeconds;
  FrameSettings frame = frameOfSize(128, 128);
  SceneFileSettings scene;
  DeviceSettings device;
  HelpFlag help;

  static const OptionTable<SweepCommand>& options() {
    static const OptionTable<SweepCommand> table = [] {
      OptionTable<SweepCommand> t = {
          textOption("--out", &SweepCommand::out, "DIR", "where results.csv, results.json, sweep.png and sweep.svg go"),
          textOption("--reference", &SweepCommand::reference, "REF.exr", "the reference image (default: render one with the path tracer)"),
          integerOption("--reference-spp", &SweepCommand::referenceSpp, 1, 1u << 20, "N", "samples per pixel of that reference"),
          textOption("--methods", &SweepCommand::methods, "LIST", "comma-separated ladders to sweep (pt, vpl, vpl-compensated, vsl, mrcs)"),
          numberOption("--budget", &SweepCommand::budgetSeconds, 0, 1e7, "SECONDS",
                       "a ladder stops after its first render slower than this"),
          flagOption("--resume", &SweepCommand::resume, "keep the rows DIR/results.json already has (same scene, size and reference)"),
          numberOption("--progressive", &SweepCommand::progressiveSeconds, 1e-3, 1e7, "SECONDS",
                       "also one progressive run per ladder, its first setting iterated this long"),
      };
      append(t, lift(&SweepCommand::frame, FrameSettings::sizeOptions()));
      append(t, lift(&SweepCommand::scene, SceneFileSettings::options()));
      append(t, lift(&SweepCommand::device, DeviceSettings::options(true, false)));
      append(t, lift(&SweepCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

volatile std::sig_atomic_t sweepInterrupted = 0;
void onSweepInterrupt(int) { sweepInterrupted = 1; }
struct SweepInterrupted {};

// The rows of a sweep to resume: DIR/results.json, which must be of the same scene, size and reference.
nlohmann::json resumedRows(const std::string& dir, const std::string& scene, const SweepOptions& sweep,
                           const std::string& referencePath) {
  const std::string path = dir + "/results.json";
  std::ifstream in(path);
  if (!in) return nlohmann::json::array();
  nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded() || !doc.contains("results") || !doc["results"].is_array())
    throw UsageError("--resume: " + path + " is not a sweep's results.json");
  auto mismatch = [&](const std::string& what) {
    throw UsageError("--resume: " + path + " is of " + what + ": another sweep (use another --out)");
  };
  if (doc.value("scene", "") != scene) mismatch("scene " + doc.value("scene", std::string("?")));
  if (doc.value("width", 0u) != sweep.width || doc.value("height", 0u) != sweep.height) mismatch("another size");
  if (doc.value("reference", "") != referencePath) mismatch("reference " + doc.value("reference", std::string("?")));
  return doc["results"];
}

// The sweep's reference: the one given, or (resumed) the one rendered before, or a path-traced one.
Image sweepReference(const SweepCommand& c, const std::string& path, bool reuse, VulkanContext& ctx,
                     PipelineLibrary& pipelines, GpuScene& scene, std::map<std::string, std::string>& header) {
  if (c.reference || reuse) {
    Image reference = readExr(path, &header);
    if (reference.width != c.frame.width || reference.height != c.frame.height)
      throw UsageError("--reference " + path + " is " + std::to_string(reference.width) + "x" +
                       std::to_string(reference.height) + ", the sweep renders " + std::to_string(c.frame.width) + "x" +
                       std::to_string(c.frame.height) + " (set --width/--height)");
    return reference;
  }
  fprintf(stderr, "sweep: no --reference given: rendering one with the path tracer, %u spp, into %s\n", c.referenceSpp,
          path.c_str());
  PathTracerPlan pt;
  pt.width = c.frame.width;
  pt.height = c.frame.height;
  pt.samplesPerPixel = c.referenceSpp;
  pt.seed = 987654321;  // apart from the seeds of the ladder's renders
  chooseLightSampler(pt, LightSampler::Auto, scene.features);
  Image reference = renderPathTraced(ctx, pipelines, scene, pt, progressBar()).image;
  writeExr(path, reference, {{"manylight.method", "pt"}, {"manylight.spp", std::to_string(c.referenceSpp)}});
  return reference;
}

void printSweepTable(const nlohmann::json& rows, const std::map<std::string, std::string>& referenceHeader) {
  for (const auto& r : rows) {
    const std::string weak = referenceWarning(referenceHeader, r["rel_mse"].get<double>());
    if (!weak.empty())
      fprintf(stderr, "sweep: warning: %s: %s\n", (r["curve"].get<std::string>() + " " + r["label"].get<std::string>()).c_str(),
              weak.c_str());
  }
  printf("| curve | setting | wall s | GPU s | relMSE | RMSE |\n|---|---|---:|---:|---:|---:|\n");
  for (const auto& r : rows)
    printf("| %s | %s | %.2f | %.2f | %.4g | %.4g |\n", r["curve"].get<std::string>().c_str(),
           r["label"].get<std::string>().c_str(), r["wall_ms"].get<double>() / 1000, r["gpu_ms"].get<double>() / 1000,
           r["rel_mse"].get<double>(), r["rmse"].get<double>());
}

}  // namespace

int sweepCommand(int argc, char** argv) {
  ArgumentList args;
  std::optional<SweepCommand> c =
      parseCommand(SweepCommand::options(), SweepCommand{}, "manylight sweep SCENE.gltf --out DIR [options]", argc, argv, &args);
  if (!c) return 0;
  if (args.positional.size() != 1) throw UsageError("sweep takes exactly one scene file");
  if (c->out.empty()) throw UsageError("sweep needs --out DIR");
  SweepOptions sweep;
  sweep.width = c->frame.width;
  sweep.height = c->frame.height;
  sweep.budgetSeconds = c->budgetSeconds;  // 0: every ladder stops after its first render
  sweep.progressiveSeconds = c->progressiveSeconds.value_or(0);
  const std::vector<std::string> ladderNames = splitList(c->methods);
  const std::vector<LadderRung> ladder = sweepLadder(ladderNames);
  const std::string dir = c->out;
  std::filesystem::create_directories(dir);

  Scene scene = loadGltf(args.positional[0], c->scene.load());
  printSceneNotes(scene);
  const std::string referencePath = c->reference.value_or(dir + "/reference.exr");
  const nlohmann::json done = c->resume ? resumedRows(dir, scene.name, sweep, referencePath) : nlohmann::json::array();
  auto ctx = openDevice(c->device);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  std::map<std::string, std::string> referenceHeader;
  const Image reference = sweepReference(*c, referencePath, c->resume && std::filesystem::exists(referencePath), *ctx,
                                         pipelines, gpuScene, referenceHeader);
  // The reference's own estimated relMSE (manylight reference writes it), for the plot and the crossings.
  const std::optional<double> ownError = estimatedRelMseOf(referenceHeader);
  const nlohmann::json referenceError = ownError ? nlohmann::json(*ownError) : nlohmann::json(nullptr);
  auto writeResults = [&](const nlohmann::json& rows) {
    nlohmann::json doc = {{"scene", scene.name}, {"width", sweep.width}, {"height", sweep.height},
                          {"reference", referencePath}, {"reference_estimated_rel_mse", referenceError},
                          {"rel_mse_epsilon", kRelMseEpsilon},
                          {"device", deviceJson(ctx->info)}, {"build", {{"commit", buildCommit()}}}, {"results", rows}};
    writeJsonFile(dir + "/results.json", doc);
    writeSweepCsv(dir + "/results.csv", rows);
  };
  // Debian's interpreter, where tools/install-deps.sh installs python3-matplotlib (another python3 earlier
  // on PATH, a pyenv one say, lacks it); MANYLIGHT_PYTHON overrides.
  const char* python = getenv("MANYLIGHT_PYTHON") ? getenv("MANYLIGHT_PYTHON") : "/usr/bin/python3";
  std::vector<std::string> plot = {python, std::string(MANYLIGHT_SOURCE_DIR) + "/tools/plot_sweep.py",
                                   dir + "/results.json", dir + "/sweep"};
  // Ctrl-C abandons the render in progress at its next submission; the rows measured are written already,
  // and are plotted before the sweep exits (130).
  std::signal(SIGINT, onSweepInterrupt);
  std::signal(SIGTERM, onSweepInterrupt);
  PassRunner::setInterruptCheck([] {
    if (sweepInterrupted) throw SweepInterrupted{};
  });
  nlohmann::json rows;
  try {
    auto log = [](const std::string& s) { fprintf(stderr, "sweep: %s\n", s.c_str()); };
    rows = runSweep(*ctx, pipelines, gpuScene, reference, ladder, sweep, log, done,
                    [&](const nlohmann::json& soFar) { writeResults(soFar); }, progressBar());
    if (sweep.progressiveSeconds > 0)
      runProgressiveCurves(*ctx, pipelines, gpuScene, reference, ladderNames, sweep, rows, log,
                           [&](const nlohmann::json& soFar) { writeResults(soFar); }, progressBar());
  } catch (const SweepInterrupted&) {
    PassRunner::setInterruptCheck({});
    destroyGpuScene(*ctx, gpuScene);
    fprintf(stderr, "sweep: interrupted; the rows measured are in %s/results.json (--resume goes on from them)\n", dir.c_str());
    if (std::filesystem::exists(dir + "/results.json")) runProgram(plot);
    return 130;
  }
  PassRunner::setInterruptCheck({});
  destroyGpuScene(*ctx, gpuScene);
  writeResults(rows);
  if (runProgram(plot) != 0)
    throw std::runtime_error("plotting failed (" + plot[0] + " " + plot[1] + "); results.csv and results.json are written");
  printSweepTable(rows, referenceHeader);
  return validationExit(*ctx, 0);
}

// ---- reference ------------------------------------------------------------------------------------

namespace {

struct ReferenceCommand {
  static constexpr const char* kGroup = "reference";
  OutputFiles output;
  std::optional<double> seconds;  // 60 where neither it nor --iterations is given
  std::optional<uint32_t> iterations;
  FrameSettings frame = frameOfSize(128, 128);
  SceneFileSettings scene;
  DeviceSettings device;
  HelpFlag help;

  static const OptionTable<ReferenceCommand>& options() {
    static const OptionTable<ReferenceCommand> table = [] {
      OptionTable<ReferenceCommand> t =
          lift(&ReferenceCommand::output, OutputFiles::options("the reference image, its estimated relMSE in its header", false));
      t.push_back(numberOption("--time", &ReferenceCommand::seconds, 0.01, 1e7, "SECONDS", "wall time to spend (default: 60)"));
      t.push_back(integerOption("--iterations", &ReferenceCommand::iterations, 2 * kMinEstimateIterations, 1u << 20, "N",
                                "iterations to render instead of a time (the same reference at any speed)"));
      append(t, lift(&ReferenceCommand::frame, FrameSettings::sizeOptions()));
      append(t, lift(&ReferenceCommand::frame, FrameSettings::seedOptions()));
      append(t, lift(&ReferenceCommand::scene, SceneFileSettings::options()));
      append(t, lift(&ReferenceCommand::device, DeviceSettings::options(true, false)));
      append(t, lift(&ReferenceCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

}  // namespace

// reference: the best unbiased image in the time (or iterations) given, with its estimated error.
int referenceCommand(int argc, char** argv) {
  ArgumentList args;
  std::optional<ReferenceCommand> c = parseCommand(ReferenceCommand::options(), ReferenceCommand{},
                                                   "manylight reference SCENE.gltf -o REF.exr [--time SECONDS] [options]",
                                                   argc, argv, &args);
  if (!c) return 0;
  if (args.positional.size() != 1) throw UsageError("reference takes exactly one scene file");
  checkOutputFiles(c->output, "reference");
  if (c->seconds && c->iterations) throw UsageError("reference: give --time or --iterations, not both");
  Scene scene = loadGltf(args.positional[0], c->scene.load());
  printSceneNotes(scene);
  auto ctx = openDevice(c->device);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  ReferenceBudget budget;
  budget.seconds = c->seconds.value_or(60);
  budget.iterations = c->iterations;
  ReferenceRender ref = renderReference(*ctx, pipelines, gpuScene, c->frame.width, c->frame.height, budget, c->frame.seed,
                                        [](const std::string& s) { fprintf(stderr, "reference: %s\n", s.c_str()); },
                                        progressBar());
  destroyGpuScene(*ctx, gpuScene);
  const std::string estimate = formatEstimatedRelMse(ref.estimatedRelMse);
  writeExr(c->output.exr, ref.image,
           {{"manylight.method", ref.args},
            {"manylight.spp", std::to_string(ref.samplesPerPixel)},
            {"manylight.renderTimeMs", std::to_string(ref.wallMs)},
            {"manylight.scene", scene.name},
            {"manylight.device", ctx->info.name},
            {kEstimatedRelMseAttribute, estimate},
            {"manylight.settings", nlohmann::json({{"reference", ref.args}, {"seed", c->frame.seed},
                                                   {"iterations", ref.iterations}, {"candidates", ref.candidates}}).dump()}});
  if (c->output.png) writePng(*c->output.png, ref.image);
  printf("reference: %s, %u iterations, %llu spp, %.1f s, estimated relMSE %s\n", ref.args.c_str(), ref.iterations,
         (unsigned long long)ref.samplesPerPixel, ref.wallMs / 1000, estimate.c_str());
  return validationExit(*ctx, 0);
}

// ---- merge ----------------------------------------------------------------------------------------

namespace {

struct MergeCommand {
  OutputFiles output;
  HelpFlag help;
  static const OptionTable<MergeCommand>& options() {
    static const OptionTable<MergeCommand> table = [] {
      OptionTable<MergeCommand> t = lift(&MergeCommand::output, OutputFiles::options("the merged image", false));
      append(t, lift(&MergeCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

}  // namespace

// merge: the sample-weighted mean of independent renders of the same image (merge.h).
int mergeCommand(int argc, char** argv) {
  ArgumentList args;
  std::optional<MergeCommand> c = parseCommand(MergeCommand::options(), MergeCommand{},
                                               "manylight merge A.exr B.exr ... -o OUT.exr [--png PREVIEW.png]", argc, argv, &args);
  if (!c) return 0;
  if (c->output.exr.empty()) throw UsageError("merge needs -o OUT.exr");
  checkOutputFiles(c->output, "merge");
  std::vector<RenderFile> inputs;
  for (const std::string& path : args.positional) inputs.push_back(readRenderFile(path));
  RenderFile merged = mergeRenders(inputs);
  writeExr(c->output.exr, merged.image, merged.attributes, merged.layers);
  if (c->output.png) writePng(*c->output.png, merged.image);
  printf("merged %zu renders: %s spp, %s ms of rendering\n", inputs.size(), merged.attributes["manylight.spp"].c_str(),
         merged.attributes["manylight.renderTimeMs"].c_str());
  return 0;
}

// ---- bench ----------------------------------------------------------------------------------------

namespace {

struct BenchCommand {
  static constexpr const char* kGroup = "bench";
  std::string suite = "standard";
  bool list = false;
  std::optional<std::string> cases;
  uint32_t repeat = 5, warmup = 1;
  std::optional<std::string> json;
  DeviceSettings device;
  HelpFlag help;

  static const OptionTable<BenchCommand>& options() {
    static const OptionTable<BenchCommand> table = [] {
      OptionTable<BenchCommand> t = {
          textOption("--suite", &BenchCommand::suite, "NAME", "which suite to run (see --list)"),
          flagOption("--list", &BenchCommand::list, "list the suites and their cases"),
          textOption("--cases", &BenchCommand::cases, "A,B,...", "run only these cases of the suite"),
          integerOption("--repeat", &BenchCommand::repeat, 1, 1000, "N", "timed runs of every case"),
          integerOption("--warmup", &BenchCommand::warmup, 0, 100, "N", "untimed runs first (pipeline compiles, first-touch memory)"),
          textOption("--json", &BenchCommand::json, "OUT.json", "write every measurement as JSON"),
      };
      append(t, lift(&BenchCommand::device, DeviceSettings::options(true, false)));
      append(t, lift(&BenchCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

}  // namespace

int benchCommand(int argc, char** argv) {
  std::optional<BenchCommand> c = parseCommand(BenchCommand::options(), BenchCommand{}, "manylight bench [options]", argc, argv);
  if (!c) return 0;
  if (c->list) {
    for (const BenchSuite& suite : benchSuites()) {
      printf("%s: %s\n", suite.name.c_str(), suite.description.c_str());
      for (const BenchCase& bc : suite.cases) printf("  %-24s %-18s %s\n", bc.name.c_str(), bc.scene.c_str(), bc.args.c_str());
    }
    return 0;
  }
  const BenchSuite suite = c->cases ? selectBenchCases(findBenchSuite(c->suite), *c->cases) : findBenchSuite(c->suite);
  auto ctx = openDevice(c->device);
  PipelineLibrary pipelines(*ctx);
  nlohmann::json results = runBench(*ctx, pipelines, suite, c->repeat, c->warmup, [](const std::string& name) {
    fprintf(stderr, "bench: %s\n", name.c_str());
  });
  if (c->json) writeJsonFile(*c->json, results);
  printf("%s on %s (%s), commit %s, %u runs after %u warm-up\n\n%s", suite.name.c_str(), ctx->info.name.c_str(),
         ctx->info.driverInfo.c_str(), buildCommit(), c->repeat, c->warmup, benchMarkdown(results).c_str());
  return validationExit(*ctx, 0);
}

// ---- compare --------------------------------------------------------------------------------------

namespace {

struct CompareCommand {
  static constexpr const char* kGroup = "compare";
  bool json = false;
  bool biasVariance = false;
  bool flip = false;  // --metric flip: FLIP's mean beside relMSE
  double pixelsPerDegree = kFlipPixelsPerDegree;
  std::optional<std::string> heatmap;
  std::optional<double> heatmapScale;
  std::optional<uint32_t> top;
  HelpFlag help;

  static const OptionTable<CompareCommand>& options() {
    static const OptionTable<CompareCommand> table = [] {
      OptionTable<CompareCommand> t = {
          flagOption("--json", &CompareCommand::json, "print the metrics as JSON"),
          choiceOption("--metric", &CompareCommand::flip, {{"relmse", false}, {"flip", true}},
                       "relmse: RMSE, relMSE, mean ratios; flip: FLIP's mean too (Andersson et al. 2020, of the "
                       "tone-mapped previews)"),
          numberOption("--pixels-per-degree", &CompareCommand::pixelsPerDegree, 1, 1000, "PPD",
                       "FLIP's viewing: pixels per degree of visual angle (default: a 3840-pixel, 0.7-m monitor at 0.7 m)"),
          flagOption("--bias-variance", &CompareCommand::biasVariance,
                     "A1.exr A2.exr ... REF.exr: independent renders (other seeds) of one estimator against the "
                     "reference: the squared bias of their mean and one render's variance, in relMSE's units"),
          textOption("--heatmap", &CompareCommand::heatmap, "OUT.png", "write a false-colour image of |A - B| (max over channels)"),
          numberOption("--heatmap-scale", &CompareCommand::heatmapScale, 1e-30, 1e30, "X",
                       "difference that maps to white (default: the largest)"),
          integerOption("--top", &CompareCommand::top, 1, 1u << 30, "N",
                        "also list the N pixel channels that carry most of the relMSE, and their share of it"),
      };
      append(t, lift(&CompareCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

// A mean ratio in JSON: null where it is not finite (a black reference).
nlohmann::json ratio(double r) { return std::isfinite(r) ? nlohmann::json(r) : nlohmann::json(nullptr); }

// compare --bias-variance A1 ... AN REF.
int compareBiasAndVariance(const CompareCommand& c, const std::vector<std::string>& files) {
  if (files.size() < 3) throw UsageError("compare --bias-variance takes two or more renders and the reference last");
  std::vector<Image> renders;
  for (size_t i = 0; i + 1 < files.size(); ++i) renders.push_back(readExr(files[i]));
  for (size_t i = 0; i + 1 < files.size(); ++i)
    if (renders[i].width != renders[0].width || renders[i].height != renders[0].height)
      throw UsageError("compare: " + files[i] + " differs in size from " + files[0]);
  const Image reference = readExr(files.back());
  if (reference.width != renders[0].width || reference.height != renders[0].height)
    throw UsageError("compare: the reference " + files.back() + " differs in size from " + files[0]);
  const BiasVariance bv = biasAndVariance(renders, reference);
  const double share = bv.expectedRelMse() > 0 ? bv.squaredBias / bv.expectedRelMse() : 0;
  if (c.json) {
    nlohmann::json j = {{"renders", bv.renders},
                        {"squared_bias", bv.squaredBias},
                        {"variance", bv.variance},
                        {"expected_rel_mse", bv.expectedRelMse()},
                        {"bias_share", share},
                        {"rel_mse_epsilon", kRelMseEpsilon},
                        {"mean_ratio", {ratio(bv.meanRatio[0]), ratio(bv.meanRatio[1]), ratio(bv.meanRatio[2])}},
                        {"non_finite_pixels", bv.nonFinitePixels}};
    printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  printf("%zu renders: squared bias %.4g (their mean's, its own noise taken out), variance %.4g a render: one render's "
         "expected relMSE %.4g, %.1f %% of it bias (epsilon %g); mean ratio r %.4f g %.4f b %.4f\n",
         bv.renders, bv.squaredBias, bv.variance, bv.expectedRelMse(), 100 * share, kRelMseEpsilon, bv.meanRatio[0],
         bv.meanRatio[1], bv.meanRatio[2]);
  if (bv.nonFinitePixels) printf("warning: %zu non-finite pixels left out\n", bv.nonFinitePixels);
  return 0;
}

}  // namespace

int compareCommand(int argc, char** argv) {
  ArgumentList args;
  std::optional<CompareCommand> c = parseCommand(
      CompareCommand::options(), CompareCommand{},
      "manylight compare A.exr B.exr [options]   (B is the reference)\n"
      "       manylight compare --bias-variance A1.exr A2.exr ... REF.exr [--json]",
      argc, argv, &args);
  if (!c) return 0;
  if (c->biasVariance) return compareBiasAndVariance(*c, args.positional);
  if (args.positional.size() != 2) throw UsageError("compare takes two EXR files: A and the reference B");
  std::map<std::string, std::string> referenceHeader;
  Image a = readExr(args.positional[0]), b = readExr(args.positional[1], &referenceHeader);
  ImageDifference d = compareImages(a, b);
  const std::string weakReference = referenceWarning(referenceHeader, d.relMse);
  if (!weakReference.empty()) fprintf(stderr, "warning: %s\n", weakReference.c_str());
  if (c->heatmap) writeDifferenceHeatmap(*c->heatmap, a, b, c->heatmapScale.value_or(0.0));
  nlohmann::json j = {{"rmse", d.rmse},
                      {"rel_mse", d.relMse},
                      {"rel_mse_epsilon", kRelMseEpsilon},
                      {"mean_ratio", {ratio(d.meanRatio[0]), ratio(d.meanRatio[1]), ratio(d.meanRatio[2])}},
                      {"max_abs_difference", d.maxAbsDifference},
                      {"max_abs_difference_pixel", {d.maxAbsDifferencePixel % a.width, d.maxAbsDifferencePixel / a.width}},
                      {"non_finite_pixels", d.nonFinitePixels}};
  std::optional<double> flip;
  if (c->flip) {
    flip = flipMaps(a, b, c->pixelsPerDegree).mean();
    j["flip"] = *flip;
    j["flip_pixels_per_degree"] = c->pixelsPerDegree;
  }
  std::vector<RelMseTerm> top;
  if (c->top) top = largestRelMseTerms(a, b, *c->top);
  static const char* kChannels[] = {"r", "g", "b"};
  for (const RelMseTerm& t : top)
    j["largest_terms"].push_back({{"pixel", {t.pixel % a.width, t.pixel / a.width}}, {"channel", kChannels[t.channel]},
                                  {"a", t.a}, {"b", t.b}, {"share", t.share}});
  if (c->json) {
    printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  printf("rmse %.6g  relMSE %.6g (epsilon %g)  mean ratio r %.4f g %.4f b %.4f  max |A-B| %.6g at (%zu, %zu)\n", d.rmse,
         d.relMse, kRelMseEpsilon, d.meanRatio[0], d.meanRatio[1], d.meanRatio[2], d.maxAbsDifference,
         d.maxAbsDifferencePixel % a.width, d.maxAbsDifferencePixel / a.width);
  if (flip) printf("FLIP %.4f (the mean of the tone-mapped previews' per-pixel FLIP, %.1f pixels per degree)\n", *flip, c->pixelsPerDegree);
  if (d.nonFinitePixels) printf("warning: %zu non-finite pixels left out\n", d.nonFinitePixels);
  for (const RelMseTerm& t : top)
    printf("  (%zu, %zu) %s: A %.6g B %.6g, %.1f%% of the relMSE\n", t.pixel % a.width, t.pixel / a.width,
           kChannels[t.channel], t.a, t.b, 100 * t.share);
  return 0;
}

// ---- raybench and devices -------------------------------------------------------------------------

namespace {

struct RayBenchCommand {
  static constexpr const char* kGroup = "raybench";
  FrameSettings frame = frameOfSize(256, 256);
  uint32_t repeat = 4;
  DeviceSettings device;
  HelpFlag help;

  static const OptionTable<RayBenchCommand>& options() {
    static const OptionTable<RayBenchCommand> table = [] {
      OptionTable<RayBenchCommand> t = lift(&RayBenchCommand::frame, FrameSettings::sizeOptions());
      t.push_back(integerOption("--repeat", &RayBenchCommand::repeat, 1, 1024, "N", "trace every ray this many times"));
      append(t, lift(&RayBenchCommand::device, DeviceSettings::options(true, false)));
      append(t, lift(&RayBenchCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

struct DevicesCommand {
  DeviceSettings device;
  HelpFlag help;
  static const OptionTable<DevicesCommand>& options() {
    static const OptionTable<DevicesCommand> table = [] {
      OptionTable<DevicesCommand> t = lift(&DevicesCommand::device, DeviceSettings::options(false, false));
      append(t, lift(&DevicesCommand::help, HelpFlag::options()));
      return t;
    }();
    return table;
  }
};

}  // namespace

int rayBenchCommand(int argc, char** argv) {
  ArgumentList args;
  std::optional<RayBenchCommand> c =
      parseCommand(RayBenchCommand::options(), RayBenchCommand{}, "manylight raybench SCENE.gltf [options]", argc, argv, &args);
  if (!c) return 0;
  if (args.positional.size() != 1) throw UsageError("raybench takes exactly one scene file");
  Scene scene = loadGltf(args.positional[0]);
  auto ctx = openDevice(c->device);
  PipelineLibrary pipelines(*ctx);
  GpuScene gpuScene = uploadScene(*ctx, scene);
  printf("%s on %s (%zu triangles, BVH depth %u)\n", scene.name.c_str(), ctx->info.name.c_str(),
         gpuScene.summary.triangles, gpuScene.summary.bvhDepth);
  const double peakGflops = measureFmaPeakGflops(*ctx, pipelines);
  printf("  FMA peak %.1f GFLOP/s (fma_peak)\n", peakGflops);
  for (const auto& line : runRayBench(*ctx, pipelines, gpuScene, c->frame.width, c->frame.height, c->repeat))
    printf("  %-30s %9zu rays %9.1f ms  %8.2f Mrays/s  (%.1f nodes + %.1f triangles a ray: %.1f%% of the FMA peak)\n",
           line.kind.c_str(), line.rays, line.gpuMs, line.raysPerSecond * 1e-6, line.nodesPerRay, line.trianglesPerRay,
           100 * line.raysPerSecond * line.flopsPerRay / (peakGflops * 1e9));
  for (const auto& r : pipelines.compileRecords()) printf("  pipeline %-20s compiled in %.0f ms\n", r.name.c_str(), r.compileMs);
  destroyGpuScene(*ctx, gpuScene);
  return validationExit(*ctx, 0);
}

int devicesCommand(int argc, char** argv) {
  std::optional<DevicesCommand> c = parseCommand(DevicesCommand::options(), DevicesCommand{}, "manylight devices", argc, argv);
  if (!c) return 0;
  for (const DeviceInfo& d : listDevices(c->device.validate))
    printf("[%u] %s (%s, vendor 0x%04x, device 0x%04x, driver %s %s; largest buffer %llu MiB, device-local heap %llu "
           "MiB, largest texel buffer %u texels)%s%s\n",
           d.index, d.name.c_str(), d.type.c_str(), d.vendorId, d.deviceId, d.driverName.c_str(), d.driverInfo.c_str(),
           (unsigned long long)(d.maxBufferBytes >> 20), (unsigned long long)(d.deviceLocalHeapBytes >> 20),
           d.maxTexelBufferElements, d.usable ? "" : ": passed over, ", d.unusableReason.c_str());
  return 0;
}

}  // namespace manylight
