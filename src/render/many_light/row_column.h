// --method mrcs: matrix row-column sampling (Hasan, Pellacini & Bala 2007) over the VPLs of instant
// radiosity. The image is a matrix A, a row per pixel and a column per light, and the image is the sum of
// its columns. Rows: R pixels stratified over the image (one per tile, jittered) gather every light with
// exact visibility, into reduced columns (gather_rows). Clustering, on the host (clustering.h): C clusters
// of low cost. Columns: one representative per cluster, picked in proportion to its reduced column's norm
// and weighted by the cluster's norm over its own, gathered into every pixel with shadow maps, as
// instant radiosity gathers its lights (the same stages, over a list of weighted entries). Unbiased with
// respect to instant radiosity's image of the same light set (the same settings and seed), compensation
// included: the compensation paths' receivers gather the same weighted representatives. The pairs of a
// light and a pixel close enough to be clamped, or nearly, are no part of the matrix: the near field
// (near_field.h) gathers them exactly.
#pragma once
#include "render/many_light/instant_radiosity.h"

namespace manylight {

// How the C rendered columns are chosen: by the clustering (the method), or, for comparison, C lights
// drawn uniformly (weight L / C) or in proportion to their flux (weight 1 / (C p)), with replacement.
enum class ColumnSelection { Clusters, Uniform, Power };

// How a row sees the lights: a shadow ray per (row, light), or the paper's way, one depth map at each row
// point looked up toward every light.
enum class RowVisibility { Ray, ShadowMap };

struct RowColumnSettings {
  InstantRadiositySettings lights;  // the light set, clamping, emission, shadow maps, direct light
  uint32_t rows = 256;              // R
  RowVisibility rowVisibility = RowVisibility::ShadowMap;
  uint32_t rowMapSize = 32;         // texels per side of a row's map
  uint32_t columns = 1024;          // C
  ColumnSelection selection = ColumnSelection::Clusters;
  uint32_t choiceSeed = 1;          // the clustering's and the representatives' random choices
  bool nearField = true;            // the near pairs gathered exactly, out of the matrix (near_field.h)
};

// Row pixels: one per tile of a grid of about `rows` tiles over the image, jittered inside its tile.
std::vector<uint32_t> stratifiedRowPixels(uint32_t width, uint32_t height, uint32_t rows, uint64_t seed);

// Passes: trace_primary [, trace_compensation] [, trace_caustics], generate_vpls (the whole light set, resident),
// [render_shadow_maps at the row points,] gather_rows, then (host) the clustering, render_shadow_maps,
// gather_vpls [and gather_compensation] for the representatives, [gather_near,] resolve_image.
RenderOutput renderRowColumn(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                             const RowColumnSettings& settings, uint32_t width, uint32_t height,
                             const ProgressFn& progress = {});

}  // namespace manylight
