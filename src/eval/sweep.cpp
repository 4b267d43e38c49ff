#include "eval/sweep.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "render/image_compare.h"
#include "render/methods.h"
#include "render/progressive.h"

namespace manylight {

std::vector<SweepSetting> sweepLadder(const std::vector<std::string>& names) {
  std::vector<const MethodLadder*> ladders;
  for (const MethodEntry* m : methodRegistry())
    for (const MethodLadder& l : m->ladders) ladders.push_back(&l);
  std::vector<SweepSetting> settings;
  for (const std::string& name : names) {
    auto it = std::find_if(ladders.begin(), ladders.end(), [&](const MethodLadder* l) { return l->name == name; });
    if (it == ladders.end()) {
      std::string known;
      for (const MethodLadder* l : ladders) known += (known.empty() ? "" : ", ") + l->name;
      throw UsageError("--methods: unknown method '" + name + "' (" + known + ")");
    }
    settings.insert(settings.end(), (*it)->settings.begin(), (*it)->settings.end());
  }
  return settings;
}

nlohmann::json runSweep(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const Image& reference,
                        const std::vector<SweepSetting>& ladder, const SweepOptions& options,
                        const std::function<void(const std::string&)>& log, const nlohmann::json& done,
                        const std::function<void(const nlohmann::json&)>& onRow) {
  nlohmann::json rows = nlohmann::json::array();
  std::set<std::string> finishedCurves;
  for (const SweepSetting& s : ladder) {
    if (finishedCurves.count(s.curve)) continue;
    auto measured = std::find_if(done.begin(), done.end(), [&](const nlohmann::json& row) {
      return row.value("curve", "") == s.curve && row.value("label", "") == s.label && row.value("args", "") == s.args;
    });
    if (measured != done.end()) {
      if (log) log(s.curve + ": " + s.label + " (measured before)");
      rows.push_back(*measured);
      if ((*measured)["wall_ms"].get<double>() > options.budgetSeconds * 1000) finishedCurves.insert(s.curve);
      continue;
    }
    if (log) log(s.curve + ": " + s.label);
    ParsedOptions parsed = parseMethodArgs(s.args + " --width " + std::to_string(options.width) + " --height " +
                                           std::to_string(options.height));
    std::string method = parsed.choice("--method", methodNames());
    MethodRun run = runMethod(method, parsed, ctx, pipelines, scene, options.width, options.height);
    ImageDifference d = compareImages(run.output.image, reference);
    nlohmann::json passes = nlohmann::json::object();
    double gpuMs = 0;
    for (const PassTiming& p : run.output.passes) {
      passes[p.name] = p.gpuMs;
      gpuMs += p.gpuMs;
    }
    rows.push_back({{"curve", s.curve}, {"label", s.label}, {"args", s.args}, {"wall_ms", run.output.wallMs},
                    {"gpu_ms", gpuMs}, {"rmse", d.rmse}, {"rel_mse", d.relMse},
                    {"mean_ratio", {d.meanRatio[0], d.meanRatio[1], d.meanRatio[2]}}, {"passes", passes},
                    {"settings", run.settings}, {"method_stats", run.output.methodStats},
                    {"non_finite_samples", run.output.nonFiniteSamples}});
    if (run.output.wallMs > options.budgetSeconds * 1000) finishedCurves.insert(s.curve);
    if (onRow) onRow(rows);
  }
  return rows;
}

// The progressive curves' rows are at least this factor apart in time.
constexpr double kProgressiveRowSpacing = 1.25;

void runProgressiveCurves(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const Image& reference,
                          const std::vector<std::string>& ladderNames, const SweepOptions& options, nlohmann::json& rows,
                          const std::function<void(const std::string&)>& log,
                          const std::function<void(const nlohmann::json&)>& onRow) {
  char budget[64];
  snprintf(budget, sizeof budget, " --time %g", options.progressiveSeconds);
  for (const std::string& name : ladderNames) {
    const SweepSetting first = sweepLadder({name}).front();
    const std::string curve = name + " progressive";
    if (log) log(curve + ": " + first.args + budget);
    ParsedOptions parsed = parseMethodArgs(first.args + budget);
    const MethodEntry& entry = findMethod(parsed.choice("--method", methodNames()));
    specialiseShaders(scene, true);
    auto record = [&](const Image& mean, double seconds, uint32_t iterations) {
      ImageDifference d = compareImages(mean, reference);
      rows.push_back({{"curve", curve}, {"label", std::to_string(iterations) + " x " + first.label},
                      {"args", first.args + budget}, {"wall_ms", seconds * 1000}, {"gpu_ms", 0.0}, {"rmse", d.rmse},
                      {"rel_mse", d.relMse}, {"mean_ratio", {d.meanRatio[0], d.meanRatio[1], d.meanRatio[2]}},
                      {"passes", nlohmann::json::object()}, {"iterations", iterations}});
      if (onRow) onRow(rows);
    };
    // A row at times growing by kProgressiveRowSpacing at least (log-spaced, as the plot's axis), and the last.
    double recordedAt = 0;
    Image last;
    double lastSeconds = 0;
    uint32_t lastIterations = 0;
    runIterations(entry, parsed, ctx, pipelines, scene, options.width, options.height, {},
                  [&](const Image& mean, double seconds, uint32_t iterations) {
                    last = mean;
                    lastSeconds = seconds;
                    lastIterations = iterations;
                    if (recordedAt > 0 && seconds < kProgressiveRowSpacing * recordedAt) return;
                    record(mean, seconds, iterations);
                    recordedAt = seconds;
                  });
    if (lastSeconds > recordedAt) record(last, lastSeconds, lastIterations);
  }
}

void writeSweepCsv(const std::string& path, const nlohmann::json& results) {
  std::set<std::string> passNames;
  for (const auto& row : results)
    for (auto it = row["passes"].begin(); it != row["passes"].end(); ++it) passNames.insert(it.key());
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "curve,label,args,wall_ms,gpu_ms,rmse,rel_mse,mean_ratio_r,mean_ratio_g,mean_ratio_b";
  for (const auto& p : passNames) out << ",gpu_ms_" << p;
  out << "\n";
  for (const auto& row : results) {
    out << row["curve"].get<std::string>() << "," << row["label"].get<std::string>() << ","
        << row["args"].get<std::string>() << "," << row["wall_ms"].get<double>() << "," << row["gpu_ms"].get<double>()
        << "," << row["rmse"].get<double>() << "," << row["rel_mse"].get<double>();
    for (int c = 0; c < 3; ++c) out << "," << row["mean_ratio"][c].get<double>();
    for (const auto& p : passNames) out << "," << (row["passes"].contains(p) ? row["passes"][p].get<double>() : 0.0);
    out << "\n";
  }
}

}  // namespace manylight
