#include "eval/sweep.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "render/image_compare.h"
#include "render/methods/run_method.h"
#include "render/progressive.h"

namespace manylight {

std::vector<LadderRung> sweepLadder(const std::vector<std::string>& names) {
  const std::vector<MethodLadder>& ladders = methodLadders();
  std::vector<LadderRung> rungs;
  for (const std::string& name : names) {
    auto it = std::find_if(ladders.begin(), ladders.end(), [&](const MethodLadder& l) { return l.name == name; });
    if (it == ladders.end()) {
      std::string known;
      for (const MethodLadder& l : ladders) known += (known.empty() ? "" : ", ") + l.name;
      throw UsageError("--methods: unknown method '" + name + "' (" + known + ")");
    }
    rungs.insert(rungs.end(), it->rungs.begin(), it->rungs.end());
  }
  return rungs;
}

namespace {

// A rung as the sweep renders it: its settings at the sweep's size (and scene options).
RenderSettings atSweepSize(RenderSettings s, const SweepOptions& options) {
  s.frame.width = options.width;
  s.frame.height = options.height;
  return s;
}

nlohmann::json errorRow(const std::string& curve, const std::string& label, const std::string& args, double wallMs,
                        const ImageDifference& d) {
  return {{"curve", curve}, {"label", label}, {"args", args}, {"wall_ms", wallMs}, {"rmse", d.rmse}, {"rel_mse", d.relMse},
          {"mean_ratio", {d.meanRatio[0], d.meanRatio[1], d.meanRatio[2]}}};
}

}  // namespace

nlohmann::json runSweep(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const Image& reference,
                        const std::vector<LadderRung>& ladder, const SweepOptions& options,
                        const std::function<void(const std::string&)>& log, const nlohmann::json& done,
                        const std::function<void(const nlohmann::json&)>& onRow, const ProgressFn& progress) {
  nlohmann::json rows = nlohmann::json::array();
  std::set<std::string> finishedCurves;
  for (size_t rung = 0; rung < ladder.size(); ++rung) {
    const LadderRung& s = ladder[rung];
    if (progress) progress(double(rung) / double(ladder.size()), s.curve + ", " + s.label);
    if (finishedCurves.count(s.curve)) continue;
    const std::string args = formatRenderArguments(s.settings);
    auto measured = std::find_if(done.begin(), done.end(), [&](const nlohmann::json& row) {
      return row.value("curve", "") == s.curve && row.value("label", "") == s.label && row.value("args", "") == args;
    });
    if (measured != done.end()) {
      if (log) log(s.curve + ": " + s.label + " (measured before)");
      rows.push_back(*measured);
      if ((*measured)["wall_ms"].get<double>() > options.budgetSeconds * 1000) finishedCurves.insert(s.curve);
      continue;
    }
    if (log) log(s.curve + ": " + s.label);
    MethodRun run = runMethod(atSweepSize(s.settings, options), ctx, pipelines, scene);
    nlohmann::json passes = nlohmann::json::object();
    double gpuMs = 0;
    for (const PassTiming& p : run.output.passes) {
      passes[p.name] = p.gpuMs;
      gpuMs += p.gpuMs;
    }
    nlohmann::json row = errorRow(s.curve, s.label, args, run.output.wallMs, compareImages(run.output.image, reference));
    row.update({{"gpu_ms", gpuMs}, {"passes", passes}, {"settings", run.settings}, {"method_stats", run.output.methodStats},
                {"non_finite_samples", run.output.nonFiniteSamples}});
    rows.push_back(std::move(row));
    if (run.output.wallMs > options.budgetSeconds * 1000) finishedCurves.insert(s.curve);
    if (onRow) onRow(rows);
  }
  if (progress) progress(1.0, "ladders");
  return rows;
}

// The progressive curves' rows are at least this factor apart in time.
constexpr double kProgressiveRowSpacing = 1.25;

void runProgressiveCurves(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const Image& reference,
                          const std::vector<std::string>& ladderNames, const SweepOptions& options, nlohmann::json& rows,
                          const std::function<void(const std::string&)>& log,
                          const std::function<void(const nlohmann::json&)>& onRow, const ProgressFn& progress) {
  for (const std::string& name : ladderNames) {
    const LadderRung first = sweepLadder({name}).front();
    const std::string curve = name + " progressive";
    RenderSettings settings = atSweepSize(first.settings, options);
    settings.progressive.seconds = options.progressiveSeconds;
    const std::string args = formatRenderArguments(first.settings) + " --time " +
                             option_detail::formatNumber(options.progressiveSeconds);
    if (log) log(curve + ": " + args);
    auto record = [&](const Image& mean, double seconds, uint32_t iterations) {
      nlohmann::json row = errorRow(curve, std::to_string(iterations) + " x " + first.label, args, seconds * 1000,
                                    compareImages(mean, reference));
      row.update({{"gpu_ms", 0.0}, {"passes", nlohmann::json::object()}, {"iterations", iterations}});
      rows.push_back(std::move(row));
      if (onRow) onRow(rows);
    };
    // A row at times growing by kProgressiveRowSpacing at least (log-spaced, as the plot's axis), and the last.
    double recordedAt = 0;
    Image last;
    double lastSeconds = 0;
    uint32_t lastIterations = 0;
    MethodCallbacks callbacks;
    if (progress) callbacks.progress = [&](double f, const std::string& stage) { progress(f, curve + ", " + stage); };
    callbacks.observe = [&](const Image& mean, double seconds, uint32_t iterations) {
      last = mean;
      lastSeconds = seconds;
      lastIterations = iterations;
      if (recordedAt > 0 && seconds < kProgressiveRowSpacing * recordedAt) return;
      record(mean, seconds, iterations);
      recordedAt = seconds;
    };
    runMethod(settings, ctx, pipelines, scene, callbacks);
    if (lastSeconds > recordedAt) record(last, lastSeconds, lastIterations);
  }
}

void writeSweepCsv(const std::string& path, const nlohmann::json& results) {
  std::set<std::string> passNames;
  for (const auto& row : results)
    for (auto it = row["passes"].begin(); it != row["passes"].end(); ++it) passNames.insert(it.key());
  writeThroughTemporary(path, [&](const std::string& partial) {
    std::ofstream out(partial);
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
    out.close();
    if (!out) throw std::runtime_error(path + ": cannot write");
  });
}

}  // namespace manylight
