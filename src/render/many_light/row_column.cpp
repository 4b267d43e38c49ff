#include "render/many_light/row_column.h"
#include "gpu/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>

#include "render/many_light/clustering.h"
#include "render/many_light/compensation.h"
#include "render/many_light/caustics.h"
#include "shaders/many_light/mrcs_types.h"
#include "render/many_light/near_field.h"
#include "render/many_light/many_light_frame.h"
#include "render/render_common.h"

namespace manylight {
namespace {

// Rows per gather_rows dispatch: llvmpipe allows 65535 loop iterations per invocation, the traversal's
// included, so with a shadow ray per row few; a map lookup has no loop, and more rows a dispatch is 12 %
// faster (16k lights, 256 rows: 653 ms against 744 ms).
constexpr uint32_t kRowsPerDispatchWithRays = 16;
constexpr uint32_t kRowsPerDispatchWithMaps = 64;

// The seed of the rows' projection (mrcs_types.h: its signs), from the choice seed: a new choice, a new P.
uint32_t projectionSeed(uint64_t choiceSeed) { return uint32_t(choiceSeed ^ (choiceSeed >> 32)) ^ 0x51f15eedu; }

class RowColumnRenderer {
 public:
  RowColumnRenderer(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const RowColumnSettings& settings,
                    uint32_t width, uint32_t height)
      : ctx_(ctx), settings_(settings), clamp_(effectiveClampValue(settings.lights, scene.summary)),
        frame_(ctx, pipelines, scene,
               ManyLightFrameSettings{width, height, 1,
                                      LightSetSettings{settings.lights.targetVpls, settings.lights.seed,
                                                       settings.lights.lightChunkCapacity, LightResidency::Resident},
                                      gatherSettings(settings.lights, clamp_, scene),
                                      settings.lights.shadowMapSize, settings.lights.throughNearMirrors}) {
    if (settings.lights.compensate)
      compensation_.emplace(frame_, settings.lights.compensateSpp, causticsApart(settings.lights.caustics, scene),
                            clamp_, settings.lights.seed);
    if (lightTracesCaustics(settings.lights.caustics, scene)) caustics_.emplace(frame_, settings.lights.seed);
  }

  RenderOutput render(const ProgressFn& progress) {
    auto start = std::chrono::steady_clock::now();
    frame_.primary.trace(0, settings_.lights.seed, renderPixelSamples(settings_.lights.iterationPixels, settings_.lights.seed),
                         settings_.lights.directSamples, frame_.direct.address);
    if (compensation_) compensation_->tracePaths(0);
    if (caustics_) caustics_->trace(0);
    frame_.lights.generate([](const LightChunk&) {});  // resident: the rows need every light at once
    if (settings_.lights.sphericalLights)
      radii_ = assignSphereRadii(frame_.stage, frame_.lights, settings_.lights.vslNeighbours);
    if (progress) progress(0.3);
    ReducedColumns columns = readLights();
    if (settings_.nearField) {
      nearField_.emplace(frame_, clamp_, gatherSettings(settings_.lights, clamp_, frame_.stage.scene), lightPoints_);
      frame_.nearRadius = nearField_->radiusUsed();
    }
    if (settings_.selection == ColumnSelection::Clusters) measureRows(columns);
    if (progress) progress(0.6);
    auto clusteringStart = std::chrono::steady_clock::now();
    std::vector<gpu::LightEntry> entries = chooseColumns(columns);
    clusteringMs_ = millisecondsSince(clusteringStart);
    gatherColumns(entries);
    if (nearField_) nearField_->gather();
    return finish(start, entries);
  }

 private:
  // The lights' positions and flux (what the spatial clusters and the power selection read), with an
  // empty direction per light, and the index of each column's light in the set. Columns are in the order
  // of the lights' keys (path and bounce), not of their slots, which the light paths' atomics decide:
  // the clustering, and so the image, are then the same from run to run. The same order for the near
  // field's lights (lightPoints_).
  ReducedColumns readLights() {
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
    ReducedColumns columns;
    columns.dims = gpu::MRCS_PROJECTION_DIMS;
    for (const Light& light : lights) {
      columns.position.push_back(light.position);
      flux_.push_back(light.flux);
      lightIndex_.push_back(light.index);
      lightPoints_.push_back({light.position, light.normal, light.index});
    }
    columns.norm.assign(columns.position.size(), 0.0f);
    columns.direction.assign(columns.position.size() * columns.dims, 0.0f);
    return columns;
  }

  // The row pass: every light against the row points, its reduced column read back as its norm and its
  // projected direction (near pairs left out: the near field's).
  void measureRows(ReducedColumns& columns) {
    rowPixels_ = stratifiedRowPixels(frame_.width, frame_.height, settings_.rows, settings_.lights.seed);
    const uint32_t rows = uint32_t(rowPixels_.size());
    Buffer rowPixels = createBufferWith<uint32_t>(ctx_, rowPixels_, "row pixels");
    const size_t slots = frame_.lights.chunks().size() * size_t(settings_.lights.lightChunkCapacity);
    Buffer reduced = createBuffer(ctx_, slots * gpu::MRCS_COLUMN_FLOATS * sizeof(float), "reduced columns");
    clearBuffer(ctx_, reduced);
    std::vector<SpecConstant> constants = sceneFeatureConstants(frame_.stage.scene);
    const GatherSettings gather = gatherSettings(settings_.lights, clamp_, frame_.stage.scene);
    addLightModelConstants(gather.model, constants);
    const Pipeline& pipeline = frame_.stage.pipelines.get("gather_rows", constants);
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
          frame_.runner.record("gather_rows", uint64_t(chunk.count) * count, [&](VkCommandBuffer cmd) {
            gpu::RowsPush push{frame_.stage.scene.sceneData.address, frame_.primary.hits(0), rowPixels.address,
                               reduced.address, frame_.counters.address(),
                               frame_.lights.all(chunk), first, count, clamp_,
                               settings_.lights.diffuseEmission ? 1u : 0u, rowMaps ? rowMaps->depths() : 0, batch,
                               settings_.rowMapSize, settings_.lights.seed, projectionSeed(settings_.choiceSeed),
                               gather.causticsApart ? 1u : 0u, frame_.nearRadius};
            dispatch(cmd, pipeline, chunk.count, push, {frame_.stage.scene.sceneTexels.set(), rowMaps ? rowMaps->set() : VK_NULL_HANDLE});
          });
      }
    }
    frame_.runner.flush();
    std::vector<float> values = downloadAll<float>(ctx_, reduced, slots * gpu::MRCS_COLUMN_FLOATS);
    for (size_t j = 0; j < columns.size(); ++j) {
      const float* column = &values[size_t(lightIndex_[j]) * gpu::MRCS_COLUMN_FLOATS];
      const float norm = std::sqrt(std::max(column[0], 0.0f));
      columns.norm[j] = std::isfinite(norm) ? norm : 0.0f;
      for (uint32_t d = 0; norm > 0 && d < columns.dims; ++d) columns.direction[j * columns.dims + d] = column[1 + d] / norm;
    }
  }

  std::vector<gpu::LightEntry> chooseColumns(const ReducedColumns& columns) {
    if (settings_.selection == ColumnSelection::Clusters) {
      clustering_ = clusterLights(columns, settings_.columns, settings_.choiceSeed);
      return pickRepresentatives(clustering_, columns, lightIndex_, settings_.choiceSeed ^ 0x9e3779b97f4a7c15ull);
    }
    return drawIndependently(columns.size());
  }

  // The baselines: C lights drawn with replacement, uniformly or in proportion to their flux.
  std::vector<gpu::LightEntry> drawIndependently(size_t lightCount) {
    std::vector<gpu::LightEntry> entries;
    if (lightCount == 0) return entries;
    std::mt19937_64 rng(settings_.choiceSeed);
    std::vector<double> cumulative(lightCount);
    double total = 0;
    for (size_t j = 0; j < lightCount; ++j)
      cumulative[j] = total += settings_.selection == ColumnSelection::Power ? flux_[j] : 1.0;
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

  // The columns: the chosen lights, each times its weight, gathered into every pixel as instant radiosity
  // gathers its lights.
  void gatherColumns(const std::vector<gpu::LightEntry>& entries) {
    if (entries.empty()) return;
    Buffer list = createBufferWith<gpu::LightEntry>(ctx_, entries, "representative lights");
    forEachSelectionPart(frame_.lights.list(list.address, uint32_t(entries.size())), ShadowMaps::kBatch,
                         [&](const gpu::LightSelection& part) {
                           frame_.mapAndGather(part, 0);
                           // The receivers gather the same weighted representatives: unbiased for theirs too.
                           if (compensation_) compensation_->gatherReceivers(part);
                         });
    frame_.runner.flush();  // before `list` goes
  }

  RenderOutput finish(std::chrono::steady_clock::time_point start, const std::vector<gpu::LightEntry>& entries) {
    RenderOutput out;
    Image compensation = compensation_ ? compensation_->layer(frame_.lights.fluxScale()) : Image{};
    frame_.resolveInto(out);
    const char* selection = settings_.selection == ColumnSelection::Clusters ? "clusters"
                            : settings_.selection == ColumnSelection::Uniform ? "uniform" : "power";
    out.methodStats = {
        {"vpl_count", frame_.lights.lightCount()},
        {"light_paths", frame_.lights.lightPaths()},
        {"light_chunks", frame_.lights.chunks().size()},
        {"bytes_per_light", LightSet::kBytesPerLight + gpu::MRCS_COLUMN_FLOATS * sizeof(float)},
        {"clamp", clampJson(clamp_)},
        {"selection", selection},
        {"rows", rowPixels_.size()},
        {"row_visibility", settings_.rowVisibility == RowVisibility::Ray ? "ray" : "shadow-map"},
        {"columns", entries.size()},
        {"zero_columns", clustering_.zeroColumns},
        {"clustering_cost", clustering_.cost},
        {"clustering_ms", clusteringMs_},
        {"pairs_contributing", frame_.counters.totals().pairsContributing},
        {"light_model", settings_.lights.sphericalLights ? "vsl" : "vpl"},
    };
    if (settings_.lights.sphericalLights) addSphereRadii(out.methodStats, settings_.lights, radii_);
    if (compensation_) compensation_->addTo(out, std::move(compensation));
    if (caustics_) caustics_->addTo(out);
    else addCausticsNotTraced(out, settings_.lights.caustics, frame_.stage.scene);
    if (nearField_) nearField_->addTo(out.methodStats);
    out.wallMs = millisecondsSince(start);
    return out;
  }

  VulkanContext& ctx_;
  const RowColumnSettings settings_;
  const float clamp_;
  ManyLightFrame frame_;
  std::optional<Compensation> compensation_;
  std::optional<Caustics> caustics_;
  std::optional<NearField> nearField_;
  std::vector<uint32_t> rowPixels_, lightIndex_;
  std::vector<NearField::Light> lightPoints_;
  std::vector<float> flux_;
  Clustering clustering_;
  double clusteringMs_ = 0;
  SphereRadiiStats radii_;
};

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

RenderOutput renderRowColumn(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                             const RowColumnSettings& settings, uint32_t width, uint32_t height,
                             const ProgressFn& progress) {
  return RowColumnRenderer(ctx, pipelines, scene, settings, width, height).render(progress);
}

}  // namespace manylight
