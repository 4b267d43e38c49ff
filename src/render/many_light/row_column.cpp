#include "render/many_light/row_column.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>

#include "gpu/stopwatch.h"
#include "render/passes.h"
#include "render/render_common.h"
#include "shaders/many_light/mrcs_types.h"

namespace manylight {
namespace {

// Rows per gather_rows dispatch: llvmpipe allows 65535 loop iterations per invocation, the traversal's
// included, so with a shadow ray per row few; a map lookup has no loop, and more rows a dispatch is 12 %
// faster (16k lights, 256 rows: 653 ms against 744 ms).
constexpr uint32_t kRowsPerDispatchWithRays = 16;
constexpr uint32_t kRowsPerDispatchWithMaps = 64;

// The seed of the rows' projection (mrcs_types.h: its signs), from the choice seed: a new choice, a new P.
uint32_t projectionSeed(uint64_t choiceSeed) { return uint32_t(choiceSeed ^ (choiceSeed >> 32)) ^ 0x51f15eedu; }

}  // namespace

std::vector<uint32_t> stratifiedRowPixels(uint32_t width, uint32_t height, uint32_t rows, uint64_t seed) {
  // A grid of tilesX x tilesY tiles of about equal sides, about `rows` of them, at most one per pixel.
  const double aspect = double(width) / height;
  uint32_t tilesX = std::clamp<uint32_t>(uint32_t(std::lround(std::sqrt(rows * aspect))), 1, width);
  uint32_t tilesY = std::clamp<uint32_t>(uint32_t(std::lround(double(rows) / tilesX)), 1, height);
  std::mt19937_64 rng(seed ^ 0x5eed0f0e5ull);
  std::vector<uint32_t> pixels;
  for (uint32_t ty = 0; ty < tilesY; ++ty)
    for (uint32_t tx = 0; tx < tilesX; ++tx) {
      uint32_t x0 = tx * width / tilesX, x1 = (tx + 1) * width / tilesX;
      uint32_t y0 = ty * height / tilesY, y1 = (ty + 1) * height / tilesY;
      uint32_t x = x0 + uint32_t(rng() % std::max(1u, x1 - x0)), y = y0 + uint32_t(rng() % std::max(1u, y1 - y0));
      pixels.push_back(y * width + x);
    }
  return pixels;
}


// The lights' positions and flux (what the spatial clusters and the power selection read), with an
// empty direction per light, and the index of each column's light in the set. Columns are in the order of
// the lights' keys (path and bounce), not of their slots, which the light paths' atomics decide: the
// clustering, and so the image, are then the same from run to run. The same order for the near field's
// lights.
RowColumnSelection::RowColumnSelection(ManyLightFrame& frame, const RowColumnSettings& settings, float clampValue,
                                       uint32_t seed)
    : frame_(frame), settings_(settings), clamp_(clampValue), seed_(seed) {
  struct Light {
    uint32_t key, index;
    glm::vec3 position, normal;
    float flux;
  };
  std::vector<Light> lights;
  for (const LightChunk& chunk : frame_.lights.chunks()) {
    std::vector<gpu::LightRecord> records = frame_.lights.download(chunk);
    for (uint32_t i = 0; i < chunk.count; ++i)
      lights.push_back({records[i].key, chunk.firstLight + i, records[i].position, records[i].normal,
                        records[i].flux.x + records[i].flux.y + records[i].flux.z});
  }
  std::sort(lights.begin(), lights.end(), [](const Light& a, const Light& b) { return a.key < b.key; });
  columns_.dims = gpu::MRCS_PROJECTION_DIMS;
  for (const Light& light : lights) {
    columns_.position.push_back(light.position);
    flux_.push_back(light.flux);
    lightIndex_.push_back(light.index);
    lightPoints_.push_back({light.position, light.normal, light.index});
  }
  columns_.norm.assign(columns_.position.size(), 0.0f);
  columns_.direction.assign(columns_.position.size() * columns_.dims, 0.0f);
}

void RowColumnSelection::measureRows() {
  VulkanContext& ctx = frame_.stage.ctx;
  rowPixels_ = stratifiedRowPixels(frame_.width, frame_.height, settings_.rows, seed_);
  const uint32_t rows = uint32_t(rowPixels_.size());
  Buffer rowPixels = createBufferWith<uint32_t>(ctx, rowPixels_, "row pixels");
  const size_t slots = frame_.lights.chunks().size() * size_t(frame_.lights.chunkCapacity());
  Buffer reduced = createBuffer(ctx, slots * gpu::MRCS_COLUMN_FLOATS * sizeof(float), "reduced columns");
  clearBuffer(ctx, reduced);
  std::vector<SpecConstant> constants = sceneFeatureConstants(frame_.stage.scene);
  const GatherConfig& gather = frame_.gather.config();
  addLightModelConstants(gather.model, constants);
  const Pipeline& pipeline = frame_.stage.pipelines.get(passShader(Pass::GatherRows), constants);
  std::optional<ShadowMaps> rowMaps;
  if (settings_.rowVisibility == RowVisibility::ShadowMap) rowMaps.emplace(frame_.stage, settings_.rowMapSize);
  // Rows in batches of the maps that exist at once, each batch in dispatches of rowsPerDispatch rows.
  for (uint32_t batch = 0; batch < rows; batch += ShadowMaps::kBatch) {
    const uint32_t batchRows = std::min(ShadowMaps::kBatch, rows - batch);
    if (rowMaps) rowMaps->renderAtPoints(frame_.primary.hits(0), rowPixels.address, batch, batchRows);
    const uint32_t rowsPerDispatch = rowMaps ? kRowsPerDispatchWithMaps : kRowsPerDispatchWithRays;
    for (uint32_t first = batch; first < batch + batchRows; first += rowsPerDispatch) {
      const uint32_t count = std::min(rowsPerDispatch, batch + batchRows - first);
      for (const LightChunk& chunk : frame_.lights.chunks())
        frame_.runner.record(passName(Pass::GatherRows), uint64_t(chunk.count) * count, [&](VkCommandBuffer cmd) {
          gpu::RowsPush push{frame_.stage.scene.sceneData.address, frame_.primary.hits(0), rowPixels.address,
                             reduced.address, frame_.counters.address(),
                             frame_.lights.all(chunk), first, count, clamp_,
                             gather.model.diffuseEmission ? 1u : 0u, rowMaps ? rowMaps->depths() : 0, batch,
                             settings_.rowMapSize, seed_, projectionSeed(settings_.choiceSeed),
                             gather.causticsApart ? 1u : 0u, frame_.nearRadius[0]};
          dispatch(cmd, pipeline, chunk.count, push, {frame_.stage.scene.sceneTexels.set(), rowMaps ? rowMaps->set() : VK_NULL_HANDLE});
        });
    }
  }
  frame_.runner.flush();
  std::vector<float> values = downloadAll<float>(ctx, reduced, slots * gpu::MRCS_COLUMN_FLOATS);
  for (size_t j = 0; j < columns_.size(); ++j) {
    const float* column = &values[size_t(lightIndex_[j]) * gpu::MRCS_COLUMN_FLOATS];
    const float norm = std::sqrt(std::max(column[0], 0.0f));
    columns_.norm[j] = std::isfinite(norm) ? norm : 0.0f;
    for (uint32_t d = 0; norm > 0 && d < columns_.dims; ++d) columns_.direction[j * columns_.dims + d] = column[1 + d] / norm;
  }
}

std::vector<gpu::LightEntry> RowColumnSelection::chooseColumns() {
  const auto start = std::chrono::steady_clock::now();
  std::vector<gpu::LightEntry> entries;
  if (settings_.columnSelection == ColumnSelection::Clusters) {
    clustering_ = clusterLights(columns_, settings_.columns, settings_.choiceSeed);
    entries = pickRepresentatives(clustering_, columns_, lightIndex_, settings_.choiceSeed ^ 0x9e3779b97f4a7c15ull);
  } else {
    entries = drawIndependently();
  }
  clusteringMs_ = millisecondsSince(start);
  columnsChosen_ = entries.size();
  return entries;
}

// The baselines: C lights drawn with replacement, uniformly or in proportion to their flux.
std::vector<gpu::LightEntry> RowColumnSelection::drawIndependently() const {
  std::vector<gpu::LightEntry> entries;
  const size_t lightCount = columns_.size();
  if (lightCount == 0) return entries;
  std::mt19937_64 rng(settings_.choiceSeed);
  std::vector<double> cumulative(lightCount);
  double total = 0;
  for (size_t j = 0; j < lightCount; ++j)
    cumulative[j] = total += settings_.columnSelection == ColumnSelection::Power ? flux_[j] : 1.0;
  const uint32_t draws = settings_.columns;
  for (uint32_t c = 0; c < draws; ++c) {
    double u = double(rng() >> 11) * 0x1.0p-53 * total;
    size_t j = std::min<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin(),
                                lightCount - 1);
    double p = (cumulative[j] - (j ? cumulative[j - 1] : 0.0)) / total;
    entries.push_back({lightIndex_[j], float(1.0 / (draws * p))});
  }
  return entries;
}

void RowColumnSelection::addTo(nlohmann::json& stats) const {
  const char* selection = settings_.columnSelection == ColumnSelection::Clusters  ? "clusters"
                          : settings_.columnSelection == ColumnSelection::Uniform ? "uniform"
                                                                                   : "power";
  stats["bytes_per_light"] = LightSet::kBytesPerLight + gpu::MRCS_COLUMN_FLOATS * sizeof(float);
  stats["selection"] = selection;
  stats["rows"] = rowPixels_.size();
  stats["row_visibility"] = settings_.rowVisibility == RowVisibility::Ray ? "ray" : "shadow-map";
  stats["columns"] = columnsChosen_;
  stats["zero_columns"] = clustering_.zeroColumns;
  stats["clustering_cost"] = clustering_.cost;
  stats["clustering_ms"] = clusteringMs_;
}

}  // namespace manylight
