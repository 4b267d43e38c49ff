#include "render/many_light/clustering.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <random>

namespace manylight {
namespace {

constexpr double kDefensiveShare = 0.1;

double uniform(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

// W, A and V of a set of columns (clustering.h), to which columns are added and from which they are taken.
struct ColumnSums {
  explicit ColumnSums(uint32_t dims) : v(dims, 0.0) {}
  void add(const ReducedColumns& c, uint32_t j, double sign = 1.0) {
    const double n = c.norm[j];
    const float* u = &c.direction[size_t(j) * c.dims];
    double uu = 0;
    for (uint32_t d = 0; d < c.dims; ++d) {
      uu += double(u[d]) * u[d];
      v[d] += sign * n * u[d];
    }
    w += sign * n;
    a += sign * n * uu;
  }
  double cost() const {
    double vv = 0;
    for (double x : v) vv += x * x;
    return std::max(0.0, 2.0 * (w * a - vv));
  }
  double w = 0, a = 0;
  std::vector<double> v;
};

LightCluster makeCluster(const ReducedColumns& columns, std::vector<uint32_t> members, bool byNorm) {
  LightCluster cluster;
  cluster.members = std::move(members);
  cluster.byNorm = byNorm;
  if (byNorm) {
    ColumnSums sums(columns.dims);
    for (uint32_t j : cluster.members) sums.add(columns, j);
    cluster.totalNorm = sums.w;
    cluster.cost = sums.cost();
  }
  return cluster;
}

// n_s |u_j - u_s|^2: what putting j beside seed s alone costs (up to the factor 2 n_j, the same for all s).
double seedDistance(const ReducedColumns& c, uint32_t j, uint32_t s) {
  const float* u = &c.direction[size_t(j) * c.dims];
  const float* v = &c.direction[size_t(s) * c.dims];
  double d2 = 0;
  for (uint32_t d = 0; d < c.dims; ++d) d2 += double(u[d] - v[d]) * (u[d] - v[d]);
  return c.norm[s] * d2;
}

// Clustering by sampling: seeds drawn in proportion to the norm (duplicates merged), every column to its
// nearest seed.
std::vector<LightCluster> clusterBySampling(const ReducedColumns& columns, const std::vector<uint32_t>& lit,
                                            uint32_t seedCount, std::mt19937_64& rng) {
  std::vector<double> cumulative(lit.size());
  double total = 0;
  for (size_t i = 0; i < lit.size(); ++i) cumulative[i] = total += columns.norm[lit[i]];
  std::vector<uint32_t> seeds;
  for (uint32_t s = 0; s < seedCount; ++s) {
    size_t i = std::upper_bound(cumulative.begin(), cumulative.end(), uniform(rng) * total) - cumulative.begin();
    seeds.push_back(lit[std::min(i, lit.size() - 1)]);
  }
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  std::vector<std::vector<uint32_t>> members(seeds.size());
  for (uint32_t j : lit) {
    size_t best = 0;
    double bestDistance = INFINITY;
    for (size_t s = 0; s < seeds.size(); ++s) {
      double d = seedDistance(columns, j, seeds[s]);
      if (d < bestDistance) bestDistance = d, best = s;
    }
    members[best].push_back(j);
  }
  std::vector<LightCluster> clusters;
  for (auto& m : members)
    if (!m.empty()) clusters.push_back(makeCluster(columns, std::move(m), true));
  return clusters;
}

// The split of a cluster along a random line through its directions at the point of least total cost:
// the least of kSplitLines lines (one line can pass almost across two groups of directions, and leave
// some of each on both sides).
constexpr int kSplitLines = 4;

struct Split {
  double cost = INFINITY;
  std::vector<uint32_t> left, right;
};

Split splitAlongLine(const ReducedColumns& columns, const LightCluster& cluster, std::mt19937_64& rng) {
  std::vector<double> line(columns.dims);
  for (double& x : line) x = uniform(rng) * 2.0 - 1.0;
  std::vector<std::pair<double, uint32_t>> keyed;
  for (uint32_t j : cluster.members) {
    double key = 0;
    for (uint32_t d = 0; d < columns.dims; ++d) key += line[d] * columns.direction[size_t(j) * columns.dims + d];
    keyed.push_back({key, j});
  }
  std::sort(keyed.begin(), keyed.end());
  ColumnSums all(columns.dims), left(columns.dims);
  for (auto& [key, j] : keyed) all.add(columns, j);
  size_t bestSplit = 1;
  Split split;
  for (size_t k = 1; k < keyed.size(); ++k) {
    left.add(columns, keyed[k - 1].second);
    ColumnSums right = all;
    for (uint32_t d = 0; d < columns.dims; ++d) right.v[d] -= left.v[d];
    right.w -= left.w;
    right.a -= left.a;
    double cost = left.cost() + right.cost();
    if (cost < split.cost) split.cost = cost, bestSplit = k;
  }
  for (size_t k = 0; k < keyed.size(); ++k) (k < bestSplit ? split.left : split.right).push_back(keyed[k].second);
  return split;
}

std::pair<LightCluster, LightCluster> splitAlongRandomLine(const ReducedColumns& columns, const LightCluster& cluster,
                                                           std::mt19937_64& rng) {
  Split best;
  for (int line = 0; line < kSplitLines; ++line) {
    Split split = splitAlongLine(columns, cluster, rng);
    if (split.cost < best.cost) best = std::move(split);
  }
  return {makeCluster(columns, std::move(best.left), true), makeCluster(columns, std::move(best.right), true)};
}

// Top-down: the costliest cluster split until there are `count` (or none can be split).
void splitCostliest(const ReducedColumns& columns, std::vector<LightCluster>& clusters, uint32_t count,
                    std::mt19937_64& rng) {
  auto cheaper = [&](size_t a, size_t b) { return clusters[a].cost < clusters[b].cost; };
  std::priority_queue<size_t, std::vector<size_t>, decltype(cheaper)> queue(cheaper);
  for (size_t i = 0; i < clusters.size(); ++i) queue.push(i);
  while (clusters.size() < count && !queue.empty()) {
    size_t i = queue.top();
    queue.pop();
    if (clusters[i].members.size() < 2 || !(clusters[i].cost > 0)) break;  // the costliest costs nothing
    auto [a, b] = splitAlongRandomLine(columns, clusters[i], rng);
    clusters[i] = std::move(a);
    clusters.push_back(std::move(b));
    queue.push(i);
    queue.push(clusters.size() - 1);
  }
}

// The lights no row saw: median splits of the longest side of the largest cluster's bounding box.
std::vector<LightCluster> clusterBySpace(const ReducedColumns& columns, std::vector<uint32_t> unseen, uint32_t count) {
  std::vector<std::vector<uint32_t>> groups{std::move(unseen)};
  while (groups.size() < count) {
    auto largest = std::max_element(groups.begin(), groups.end(),
                                    [](const auto& a, const auto& b) { return a.size() < b.size(); });
    if (largest->size() < 2) break;
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (uint32_t j : *largest) lo = glm::min(lo, columns.position[j]), hi = glm::max(hi, columns.position[j]);
    glm::vec3 extent = hi - lo;
    int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    std::vector<uint32_t>& g = *largest;
    auto middle = g.begin() + g.size() / 2;
    std::nth_element(g.begin(), middle, g.end(),
                     [&](uint32_t a, uint32_t b) { return columns.position[a][axis] < columns.position[b][axis]; });
    std::vector<uint32_t> upper(middle, g.end());
    g.erase(middle, g.end());
    groups.push_back(std::move(upper));
  }
  std::vector<LightCluster> clusters;
  for (auto& g : groups) clusters.push_back(makeCluster(columns, std::move(g), false));
  return clusters;
}

}  // namespace

double clusterCost(const ReducedColumns& columns, const std::vector<uint32_t>& members) {
  ColumnSums sums(columns.dims);
  for (uint32_t j : members) sums.add(columns, j);
  return sums.cost();
}

Clustering clusterLights(const ReducedColumns& columns, uint32_t clusterCount, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<uint32_t> lit, unseen;
  for (uint32_t j = 0; j < columns.size(); ++j) (columns.norm[j] > 0 ? lit : unseen).push_back(j);
  Clustering result;
  result.zeroColumns = uint32_t(unseen.size());
  if (columns.size() == 0 || clusterCount == 0) return result;
  uint32_t unseenShare = 0;
  if (!unseen.empty()) {
    double share = lit.empty() ? clusterCount : std::ceil(0.25 * clusterCount);
    unseenShare = uint32_t(std::clamp<double>(share, 1, double(unseen.size())));
  }
  const uint32_t litShare = lit.empty() ? 0 : std::max<uint32_t>(1, clusterCount - std::min(unseenShare, clusterCount - 1));
  if (!lit.empty()) {
    uint32_t seeds = std::max<uint32_t>(1, (2 * litShare + 2) / 3);
    result.clusters = clusterBySampling(columns, lit, seeds, rng);
    splitCostliest(columns, result.clusters, litShare, rng);
  }
  if (!unseen.empty()) {
    uint32_t count = std::min(unseenShare, clusterCount - uint32_t(result.clusters.size()));
    for (LightCluster& c : clusterBySpace(columns, std::move(unseen), std::max(count, 1u)))
      result.clusters.push_back(std::move(c));
  }
  for (const LightCluster& c : result.clusters) result.cost += c.cost;
  return result;
}

std::vector<gpu::LightEntry> pickRepresentatives(const Clustering& clustering, const ReducedColumns& columns,
                                                 const std::vector<uint32_t>& lightIndex, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<gpu::LightEntry> entries;
  for (const LightCluster& cluster : clustering.clusters) {
    const double u = uniform(rng);
    uint32_t pick = cluster.members.back();
    double weight = double(cluster.members.size());
    if (cluster.byNorm) {
      // p_j = (1 - e) |rho_j| / W + e / m: defensive, so that a light the rows barely saw (a tiny norm)
      // but that lights pixels between them is never weighted by more than m / e.
      const double m = double(cluster.members.size());
      auto probability = [&](uint32_t j) {
        return (1.0 - kDefensiveShare) * columns.norm[j] / cluster.totalNorm + kDefensiveShare / m;
      };
      double sum = 0;
      for (uint32_t j : cluster.members)
        if ((sum += probability(j)) > u) {
          pick = j;
          break;
        }
      weight = 1.0 / probability(pick);
    } else {
      pick = cluster.members[std::min<size_t>(size_t(u * cluster.members.size()), cluster.members.size() - 1)];
    }
    entries.push_back({lightIndex[pick], float(weight)});
  }
  return entries;
}

}  // namespace manylight
