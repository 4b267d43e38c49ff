// Row-column sampling's clustering of lights (Hasan, Pellacini & Bala 2007, section 4), on the host,
// from the reduced columns the row pass measured. Host only: no device, tested on synthetic matrices.
//
// A light j has a reduced column rho_j (its contributions at the R row points); the cost of a cluster K is
//     cost(K) = sum_{i,j in K} |rho_i| |rho_j| |rho_i/|rho_i| - rho_j/|rho_j||^2,
// the variance (up to a constant) of estimating the cluster's sum from one light picked with probability
// proportional to its norm. With W = sum |rho|, A = sum |rho| |u|^2, V = sum |rho| u (u = the direction),
// cost(K) = 2 (W A - |V|^2): sums, so a split's cost is found in one sweep.
#pragma once
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

#include "shaders/many_light/vpl_types.h"

namespace manylight {

// The reduced columns of n lights: norm[j] = |rho_j|; direction[j * dims ...] = P rho_j / |rho_j| (its
// projected direction; zero where the norm is zero); position[j], for the lights no row saw.
struct ReducedColumns {
  uint32_t dims = 0;
  std::vector<float> norm;
  std::vector<float> direction;
  std::vector<glm::vec3> position;
  size_t size() const { return norm.size(); }
};

struct LightCluster {
  std::vector<uint32_t> members;  // column indices
  bool byNorm = true;             // false: lights no row saw, represented uniformly
  double totalNorm = 0;
  double cost = 0;
};

struct Clustering {
  std::vector<LightCluster> clusters;
  double cost = 0;               // the sum of the clusters' costs (the zero-norm ones cost 0 by it)
  uint32_t zeroColumns = 0;      // lights no row saw
};

// clusterCount clusters (fewer where there are fewer lights; one more where C = 1 and both kinds exist). The lights some row saw: about 2/3
// of their share of the clusters as seeds drawn in proportion to the norm, every light assigned to the
// seed of the least cost, then the costliest cluster split at the best point along the best of a few random
// lines through its directions until the share is reached. The lights no row saw may still light pixels between the
// rows, where no row measured them: a weight of one cluster's size on one of them is a splotch. They get
// up to a quarter of the clusters, so that where they are few each is rendered exactly (a cluster of
// its own, weight 1); where they are many, clusters split at the median of the longest side of their
// bounding box, each represented by a light picked uniformly.
Clustering clusterLights(const ReducedColumns& columns, uint32_t clusterCount, uint64_t seed);

// One representative per cluster, as gather entries: j with probability |rho_j| / W and weight W / |rho_j|
// (uniform clusters: probability 1 / size, weight size), so the sum of the entries' columns is an
// unbiased estimate of the sum of every light's. lightIndex maps a column to its light in the set.
std::vector<gpu::LightEntry> pickRepresentatives(const Clustering& clustering, const ReducedColumns& columns,
                                                 const std::vector<uint32_t>& lightIndex, uint64_t seed);

// The cost of one set of columns (cost(K) above), for tests and reports.
double clusterCost(const ReducedColumns& columns, const std::vector<uint32_t>& members);

}  // namespace manylight
