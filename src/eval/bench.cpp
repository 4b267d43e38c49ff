#include "eval/bench.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "eval/fma_peak.h"
#include "scene/gltf_loader.h"
#include "render/methods/method_table.h"
#include "render/methods/run_method.h"
#include "eval/stats.h"

namespace manylight {

// The suites; their cases come from the method table, in its order.
const std::vector<BenchSuite>& benchSuites() {
  static const std::vector<BenchSuite> suites = [] {
    std::vector<BenchSuite> all = {
        {"tiny", "smoke test for CI on lavapipe: every pass once, seconds in all", {}},
        {"standard", "256x256: the path tracer and instant radiosity on both bundled scenes (minutes on lavapipe)", {}},
        {"gpu", "1024x1024 and 64k VPLs: sized for discrete GPUs", {}},
    };
    for (const MethodBenchCase& c : methodBenchCases()) {
      auto suite = std::find_if(all.begin(), all.end(), [&](const BenchSuite& s) { return s.name == c.suite; });
      if (suite == all.end()) throw std::logic_error("bench case " + c.name + " names no suite " + c.suite);
      suite->cases.push_back({c.name, c.scene, c.args});
    }
    return all;
  }();
  return suites;
}

const BenchSuite& findBenchSuite(const std::string& name) {
  std::string names;
  for (const auto& s : benchSuites()) {
    if (s.name == name) return s;
    names += (names.empty() ? "" : ", ") + s.name;
  }
  throw UsageError("--suite: unknown suite '" + name + "' (choose from: " + names + ")");
}

BenchSuite selectBenchCases(const BenchSuite& suite, const std::string& names) {
  std::set<std::string> wanted;
  std::stringstream list(names);
  for (std::string name; std::getline(list, name, ',');)
    if (!name.empty()) wanted.insert(name);
  BenchSuite selected = suite;
  selected.cases.clear();
  std::string known;
  for (const BenchCase& c : suite.cases) {
    known += (known.empty() ? "" : ", ") + c.name;
    if (wanted.erase(c.name)) selected.cases.push_back(c);
  }
  if (!wanted.empty())
    throw UsageError("--cases: suite " + suite.name + " has no case '" + *wanted.begin() + "' (its cases: " + known + ")");
  return selected;
}

std::string hashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  // A benchmark must name the exact scene it ran: an unreadable file has no hash (FNV of nothing).
  if (!in) throw std::runtime_error(path + ": cannot be read to hash it");
  uint64_t h = 1469598103934665603ull;
  for (char c; in.get(c);) h = (h ^ uint8_t(c)) * 1099511628211ull;
  std::ostringstream out;
  out << std::hex << h;
  return out.str();
}

namespace {

nlohmann::json summarize(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  size_t n = values.size();
  double median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  return {{"median_ms", median}, {"min_ms", values.front()}, {"max_ms", values.back()}};
}

// The work a pass did in one run, in the unit its speed is quoted in: camera samples for the path
// tracer and the primary hits, shadow-map texels (one ray each) and (pixel, light) pairs for the gather
// of every light. Passes whose work the settings do not say (row-column sampling's maps, which serve rows
// and columns at once) have none.
std::optional<std::pair<std::string, double>> passWork(const std::string& pass, const MethodRun& run) {
  const RenderSettings& s = run.ran;
  const double pixelSamples = double(s.frame.width) * s.frame.height * s.frame.samplesPerPixel.value_or(1);
  const bool everyLight = isManyLight(s.method) && s.manyLight.selection.selection == LightSelection::All;
  const double lights = run.output.methodStats.value("vpl_count", 0.0);
  if (pass == passName(Pass::TracePaths) || pass == passName(Pass::TracePrimary))
    return std::pair{std::string("samples"), pixelSamples};
  if (pass == passName(Pass::RenderShadowMaps) && everyLight && run.read.count(ShadowMapSettings::kGroup))
    return std::pair{std::string("texels"), lights * std::pow(double(s.manyLight.shadowMaps.size), 2)};
  if (pass == passName(Pass::GatherVpls) && everyLight) return std::pair{std::string("pairs"), pixelSamples * lights};
  return std::nullopt;
}

// One more run of a case with the pipelines that count their floating-point work (render_types.h:
// SPEC_COUNT_WORK), each piece its own batch so that what is counted is known by pass: the operations of
// each pass, by name. Not timed (counting and the extra waits slow it).
std::map<std::string, double> countedFlopsByPass(VulkanContext& ctx, PipelineLibrary& pipelines,
                                                 const RenderSettings& settings, GpuScene& scene) {
  struct CountingRun {
    PipelineLibrary& pipelines;
    explicit CountingRun(PipelineLibrary& p) : pipelines(p) {
      pipelines.setCountWork(true);
      PassRunner::setOnePiecePerBatch(true);
    }
    ~CountingRun() {  // also when the run throws
      pipelines.setCountWork(false);
      PassRunner::setOnePiecePerBatch(false);
    }
  } counting(pipelines);
  std::map<std::string, double> flops;
  for (const PassTiming& p : runMethod(settings, ctx, pipelines, scene).output.passes) flops[p.name] = p.countedFlops;
  return flops;
}

nlohmann::json runCase(VulkanContext& ctx, PipelineLibrary& pipelines, const BenchCase& c, uint32_t repeat,
                       uint32_t warmup, double peakGflops) {
  const RenderSettings settings = parseRenderSettings(c.args);
  const uint32_t width = settings.frame.width, height = settings.frame.height;
  std::string path = std::string(MANYLIGHT_SOURCE_DIR) + "/scenes/" + c.scene;
  GpuScene scene = uploadScene(ctx, loadGltf(path));
  std::map<std::string, std::vector<double>> passMs;
  std::map<std::string, std::pair<std::string, double>> work;  // of the last run: every run does the same
  std::vector<std::string> passOrder;
  std::vector<double> wall, gpuTotal;
  nlohmann::json settingsRun;
  RenderSettings ran;
  // Pipelines this case compiled first (a variant an earlier case built is reused): the LLVM JIT on lavapipe.
  const size_t compilesBefore = pipelines.compileRecords().size();
  for (uint32_t run = 0; run < warmup + repeat; ++run) {
    MethodRun r = runMethod(settings, ctx, pipelines, scene);
    settingsRun = r.settings;
    ran = r.ran;
    if (run < warmup) continue;
    double total = 0;
    for (const PassTiming& p : r.output.passes) {
      if (!passMs.count(p.name)) passOrder.push_back(p.name);
      passMs[p.name].push_back(p.gpuMs);
      if (auto w = passWork(p.name, r)) work[p.name] = *w;
      total += p.gpuMs;
    }
    wall.push_back(r.output.wallMs);
    gpuTotal.push_back(total);
  }
  double compileMs = 0;
  const size_t compilesAfter = pipelines.compileRecords().size();
  for (size_t i = compilesBefore; i < compilesAfter; ++i) compileMs += pipelines.compileRecords()[i].compileMs;
  // The automatic method decides from its pilot's timings, which counting changes: the counting run
  // renders the plan the timed runs rendered.
  const std::map<std::string, double> flops = countedFlopsByPass(ctx, pipelines, ran, scene);
  destroyGpuScene(ctx, scene);
  nlohmann::json passes = nlohmann::json::array();
  for (const auto& name : passOrder) {
    nlohmann::json p = summarize(passMs[name]);
    p["name"] = name;
    const auto w = work.find(name);
    if (w != work.end() && p["median_ms"].get<double>() > 0) {
      p["work"] = {{"unit", w->second.first}, {"count", w->second.second}};
      p["per_second"] = w->second.second / (p["median_ms"].get<double>() * 1e-3);  // at the median time
    }
    // The counted operations per second at the median time, as a share of the FMA peak: a lower bound,
    // what the shaders do not count (render_types.h) left out. None for a pass that counts nothing.
    if (auto f = flops.find(name); f != flops.end() && f->second > 0 && p["median_ms"].get<double>() > 0) {
      p["counted_flops"] = f->second;
      if (w != work.end()) p["counted_flops_per_unit"] = f->second / w->second.second;
      p["fma_share"] = f->second / (p["median_ms"].get<double>() * 1e-3) / (peakGflops * 1e9);
    }
    passes.push_back(p);
  }
  return {{"name", c.name}, {"scene", c.scene}, {"scene_hash", hashFile(path)}, {"args", c.args},
          {"width", width}, {"height", height}, {"settings", settingsRun}, {"passes", passes},
          {"gpu_ms_total", summarize(gpuTotal)}, {"wall_ms", summarize(wall)},
          {"pipeline_compile_ms", compileMs}, {"pipelines_compiled", compilesAfter - compilesBefore}};
}

}  // namespace

nlohmann::json runBench(VulkanContext& ctx, PipelineLibrary& pipelines, const BenchSuite& suite, uint32_t repeat,
                        uint32_t warmup, const std::function<void(const std::string&)>& log) {
  const double peakGflops = measureFmaPeakGflops(ctx, pipelines);
  nlohmann::json cases = nlohmann::json::array();
  for (const BenchCase& c : suite.cases) {
    if (log) log(c.name);
    cases.push_back(runCase(ctx, pipelines, c, repeat, warmup, peakGflops));
  }
  nlohmann::json device = deviceJson(ctx.info);
  return {{"suite", suite.name}, {"device", device}, {"build", {{"commit", buildCommit()}}},
          {"repeat", repeat}, {"warmup", warmup}, {"fma_peak_gflops", peakGflops}, {"cases", cases}};
}

namespace {
std::string formatRate(double perSecond) {
  char text[32];
  snprintf(text, sizeof(text), perSecond >= 1e6 ? "%.2f M" : "%.0f k", perSecond >= 1e6 ? perSecond * 1e-6 : perSecond * 1e-3);
  return text;
}
}  // namespace

std::string benchMarkdown(const nlohmann::json& results) {
  std::ostringstream out;
  out << "| case | pass | median ms | min ms | max ms | rate | FMA share |\n|---|---|---:|---:|---:|---:|---:|\n";
  char line[256];
  for (const auto& c : results["cases"]) {
    for (const auto& p : c["passes"]) {
      std::string rate;
      if (p.contains("per_second"))
        rate = formatRate(p["per_second"].get<double>()) + " " + p["work"]["unit"].get<std::string>() + "/s";
      char share[16] = "";
      if (p.contains("fma_share")) snprintf(share, sizeof(share), "%.1f %%", 100 * p["fma_share"].get<double>());
      snprintf(line, sizeof(line), "| %s | %s | %.2f | %.2f | %.2f | %s | %s |\n", c["name"].get<std::string>().c_str(),
               p["name"].get<std::string>().c_str(), p["median_ms"].get<double>(), p["min_ms"].get<double>(),
               p["max_ms"].get<double>(), rate.c_str(), share);
      out << line;
    }
    snprintf(line, sizeof(line), "| %s | **wall** | %.2f | %.2f | %.2f | | |\n", c["name"].get<std::string>().c_str(),
             c["wall_ms"]["median_ms"].get<double>(), c["wall_ms"]["min_ms"].get<double>(),
             c["wall_ms"]["max_ms"].get<double>());
    out << line;
  }
  return out.str();
}

}  // namespace manylight
