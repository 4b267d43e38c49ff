#include "render/many_light/sphere_radii.h"
#include "gpu/stopwatch.h"

#include <algorithm>
#include <chrono>

#include "render/many_light/nearest_lights.h"

namespace manylight {

SphereRadiiStats assignSphereRadii(StageContext& stage, LightSet& lights, uint32_t k) {
  auto start = std::chrono::steady_clock::now();
  stage.runner.flush();  // the light set's last batch
  std::vector<std::vector<gpu::LightRecord>> records;
  std::vector<glm::vec3> positions;
  positions.reserve(lights.lightCount());
  for (const LightChunk& chunk : lights.chunks()) {
    records.push_back(lights.download(chunk));
    for (const gpu::LightRecord& r : records.back()) positions.push_back(r.position);
  }
  std::vector<float> radii = kthNearestDistance(positions, k);
  size_t next = 0;
  for (size_t c = 0; c < records.size(); ++c) {
    for (gpu::LightRecord& r : records[c]) r.radius = radii[next++];
    lights.upload(lights.chunks()[c], records[c]);
  }
  SphereRadiiStats stats;
  if (!radii.empty()) {
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    stats.medianRadius = radii[radii.size() / 2];
    double diagonal = glm::length(stage.scene.data.boundsMax - stage.scene.data.boundsMin);
    stats.medianRadiusRelative = diagonal > 0 ? stats.medianRadius / diagonal : 0.0;
  }
  stats.milliseconds = millisecondsSince(start);
  return stats;
}

}  // namespace manylight
