// `manylight sweep`: what accuracy costs in time. Renders a ladder of settings for each method, measures
// per-pass GPU time and wall time, and the error against a reference; writes results.csv, results.json
// and an error-against-time plot (tools/plot_sweep.py).
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gpu/programs.h"
#include "render/image.h"
#include "render/methods/method_table.h"
#include "scene/gpu_scene.h"

namespace manylight {

// The ladders of the method table (method_table.h), by name ("pt", "vpl", "vpl-compensated"), in the order
// given; UsageError naming the known ones for any other.
std::vector<LadderRung> sweepLadder(const std::vector<std::string>& names);

struct SweepOptions {
  uint32_t width = 128, height = 128;
  double budgetSeconds = 60;  // a curve stops after its first render slower than this (wall)
  // > 0: for every ladder, one progressive run of its first (cheapest) setting for this long, a row after
  // each iteration: the curve "NAME progressive", one render per method instead of one per point.
  double progressiveSeconds = 0;
};

// The progressive curves' runs (options.progressiveSeconds), one row per iteration, appended to `rows`.
void runProgressiveCurves(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const Image& reference,
                          const std::vector<std::string>& ladderNames, const SweepOptions& options, nlohmann::json& rows,
                          const std::function<void(const std::string&)>& log,
                          const std::function<void(const nlohmann::json&)>& onRow = {}, const ProgressFn& progress = {});

// Renders every setting (respecting the budget) and returns the results (one row per rendered setting).
// Rows of `done` (a resumed sweep's) whose curve, label and args (formatRenderArguments) a rung has are
// kept instead of rendered again, and count toward their curve's budget. `onRow` gets the rows so far after each new one
// (the sweep writes its files then, so an interrupted sweep keeps what it measured).
// `progress` gets the share of the ladder's rungs done, and the rung in progress.
nlohmann::json runSweep(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const Image& reference,
                        const std::vector<LadderRung>& ladder, const SweepOptions& options,
                        const std::function<void(const std::string&)>& log, const nlohmann::json& done = nlohmann::json::array(),
                        const std::function<void(const nlohmann::json&)>& onRow = {}, const ProgressFn& progress = {});

// results.csv: one row per setting; the columns: curve, label, args, wall_ms, gpu_ms, rmse, rel_mse,
// mean_ratio_{r,g,b}, then gpu_ms of every pass (0 where a method has no such pass).
void writeSweepCsv(const std::string& path, const nlohmann::json& results);

}  // namespace manylight
