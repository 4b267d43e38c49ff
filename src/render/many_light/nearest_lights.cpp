#include "render/many_light/nearest_lights.h"

#include <algorithm>
#include <cmath>
#include <queue>

namespace manylight {
namespace {

// The k smallest squared distances, in a max-heap.
class NearestK {
 public:
  explicit NearestK(uint32_t k) : k_(k) {}
  void offer(float d2) {
    if (heap_.size() < k_) {
      heap_.push(d2);
    } else if (d2 < heap_.top()) {
      heap_.pop();
      heap_.push(d2);
    }
  }
  bool full() const { return heap_.size() == k_; }
  float kth2() const { return heap_.top(); }

 private:
  const uint32_t k_;
  std::priority_queue<float> heap_;
};

// A balanced k-d tree over the points: every node splits its range of `order_` at the middle, along the
// widest side of the range's bounding box, so node n's children are 2n + 1 and 2n + 2. Light sets are
// anything but uniform (VPLs crowd the corner beside a light): a uniform grid's cells then hold
// thousands, where the tree's depth only grows as the logarithm.
class KdTree {
 public:
  static constexpr uint32_t kLeafSize = 8;

  explicit KdTree(const std::vector<glm::vec3>& points) : points_(points), order_(points.size()) {
    for (uint32_t i = 0; i < order_.size(); ++i) order_[i] = i;
    build(0, 0, uint32_t(order_.size()));
  }

  float kthNearest(uint32_t i, uint32_t k) const {
    NearestK nearest(k);
    search(0, 0, uint32_t(order_.size()), i, nearest);
    return std::sqrt(nearest.kth2());
  }

 private:
  struct Split {
    int axis = -1;  // -1: a leaf
    float value = 0;
  };

  void build(size_t node, uint32_t begin, uint32_t end) {
    if (end - begin <= kLeafSize) return;
    if (splits_.size() <= node) splits_.resize(2 * node + 1);
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (uint32_t i = begin; i < end; ++i) lo = glm::min(lo, points_[order_[i]]), hi = glm::max(hi, points_[order_[i]]);
    const glm::vec3 extent = hi - lo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    const uint32_t middle = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
                     [&](uint32_t a, uint32_t b) { return points_[a][axis] < points_[b][axis]; });
    splits_[node] = Split{axis, points_[order_[middle]][axis]};
    build(2 * node + 1, begin, middle);
    build(2 * node + 2, middle, end);
  }

  // Points left of the middle have coordinates <= the split value, those from it on >= it.
  void search(size_t node, uint32_t begin, uint32_t end, uint32_t query, NearestK& nearest) const {
    const glm::vec3 q = points_[query];
    if (end - begin <= kLeafSize) {
      for (uint32_t i = begin; i < end; ++i)
        if (order_[i] != query) {
          glm::vec3 d = points_[order_[i]] - q;
          nearest.offer(glm::dot(d, d));
        }
      return;
    }
    const Split& s = splits_[node];
    const uint32_t middle = begin + (end - begin) / 2;
    const float gap = q[s.axis] - s.value;
    const bool leftFirst = gap < 0;
    search(leftFirst ? 2 * node + 1 : 2 * node + 2, leftFirst ? begin : middle, leftFirst ? middle : end, query, nearest);
    if (!nearest.full() || gap * gap < nearest.kth2())
      search(leftFirst ? 2 * node + 2 : 2 * node + 1, leftFirst ? middle : begin, leftFirst ? end : middle, query, nearest);
  }

  const std::vector<glm::vec3>& points_;
  std::vector<uint32_t> order_;
  std::vector<Split> splits_;
};

}  // namespace

std::vector<float> kthNearestDistance(const std::vector<glm::vec3>& points, uint32_t k) {
  std::vector<float> distance(points.size(), 0.0f);
  if (points.size() < 2 || k == 0) return distance;
  const uint32_t wanted = uint32_t(std::min<size_t>(k, points.size() - 1));
  KdTree tree(points);
  for (uint32_t i = 0; i < points.size(); ++i) distance[i] = tree.kthNearest(i, wanted);
  return distance;
}

}  // namespace manylight
