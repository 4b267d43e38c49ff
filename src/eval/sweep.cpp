#include "sweep.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "image_compare.h"
#include "methods.h"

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
