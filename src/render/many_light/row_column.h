// Matrix row-column sampling (Hasan, Pellacini & Bala 2007), the light selection stages of the many-light
// pipeline. The image is a matrix A, a row per pixel and a column per light, and the image is the sum of
// its columns. Rows: R pixels stratified over the image (one per tile, jittered) gather every light with
// exact visibility, into reduced columns (gather_rows). Clustering, on the host (clustering.h): C clusters
// of low cost. Columns: one representative per cluster, picked in proportion to its reduced column's norm
// and weighted by the cluster's norm over its own, which the pipeline gathers into every pixel as it
// gathers every light (the same stages, over a list of weighted entries). Unbiased with respect to the
// image of every light of the same light set (the same settings and seed), compensation included: the
// compensation paths' receivers gather the same weighted representatives. The pairs of a light and a
// pixel close enough to be clamped, or nearly, are no part of the matrix: the near field (near_field.h)
// gathers them exactly.
#pragma once
#include <nlohmann/json.hpp>
#include <vector>

#include "render/many_light/clustering.h"
#include "render/many_light/many_light_frame.h"
#include "render/many_light/near_field.h"
#include "render/many_light/settings.h"

namespace manylight {

// Row pixels: one per tile of a grid of about `rows` tiles over the image, jittered inside its tile.
std::vector<uint32_t> stratifiedRowPixels(uint32_t width, uint32_t height, uint32_t rows, uint64_t seed);

class RowColumnSelection {
 public:
  // Reads the frame's light set back (resident and complete, radii assigned): each column's light.
  RowColumnSelection(ManyLightFrame& frame, const RowColumnSettings& settings, float clampValue, uint32_t seed);

  // The lights as the near field's candidate search reads them, in the columns' order.
  const std::vector<NearField::Light>& lightPoints() const { return lightPoints_; }
  // The row pass (gather_rows, after the rows' maps where rows see through maps): every light against
  // the row points, each reduced column read back as its norm and its projected direction (the frame's
  // near pairs left out: the near field's). Only the clustering reads the rows.
  void measureRows();
  // The columns: the clusters' representatives (or the uniform or flux-proportional baselines), each
  // with its weight.
  std::vector<gpu::LightEntry> chooseColumns();
  // Its rows, columns and clustering, into the method's stats.
  void addTo(nlohmann::json& stats) const;

 private:
  std::vector<gpu::LightEntry> drawIndependently() const;

  ManyLightFrame& frame_;
  const RowColumnSettings settings_;
  const float clamp_;
  const uint32_t seed_;
  ReducedColumns columns_;
  std::vector<uint32_t> rowPixels_, lightIndex_;
  std::vector<NearField::Light> lightPoints_;
  std::vector<float> flux_;
  Clustering clustering_;
  size_t columnsChosen_ = 0;
  double clusteringMs_ = 0;
};

}  // namespace manylight
