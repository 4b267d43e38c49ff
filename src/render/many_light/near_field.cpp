#include "render/many_light/near_field.h"

#include "render/passes.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "shaders/many_light/mrcs_types.h"
#include "render/render_common.h"

namespace manylight {
namespace {

// A uniform grid of cell side r over the receivers: a light's candidates lie in the 27 cells around it.
class ReceiverGrid {
 public:
  ReceiverGrid(const std::vector<gpu::PrimaryHit>& hits, float cell) : hits_(hits), cell_(cell) {
    for (uint32_t i = 0; i < hits.size(); ++i)
      if (hits[i].valid != gpu::HIT_NONE && finite(hits[i].surface.position))
        cells_[cellOf(hits[i].surface.position)].push_back(i);
  }

  // fn(pixel) for every receiver closer to p than r (r^2 widened by 1e-4, so that no pair the device
  // finds closer than r is missed by rounding).
  template <class Fn>
  void forEachNear(glm::vec3 p, float r, Fn&& fn) const {
    if (!finite(p)) return;  // no pair of it can be near (the device's distance test fails too)
    const glm::i64vec3 c = cellOf(p);
    const float reach2 = r * r * (1.0f + 1e-4f);
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(c + glm::i64vec3(dx, dy, dz));
          if (it == cells_.end()) continue;
          for (uint32_t pixel : it->second) {
            const glm::vec3 d = p - hits_[pixel].surface.position;
            if (glm::dot(d, d) < reach2) fn(pixel);
          }
        }
  }

 private:
  static bool finite(glm::vec3 p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }
  // Clamped so that the conversion is defined however far a point lies in cells (cells that far are
  // merged: their receivers are tested by distance all the same).
  glm::i64vec3 cellOf(glm::vec3 p) const {
    return glm::i64vec3(glm::clamp(glm::floor(glm::dvec3(p) / double(cell_)), glm::dvec3(-0x1p60), glm::dvec3(0x1p60)));
  }
  // Cells are keyed by their coordinates themselves: a light visits each of its 27 cells once (keys
  // that could collide would list a receiver twice, and count its pair twice).
  struct CellHash {
    size_t operator()(const glm::i64vec3& c) const {
      uint64_t h = uint64_t(c.x) * 0x9e3779b97f4a7c15ull;
      h = (h ^ (h >> 29) ^ uint64_t(c.y)) * 0xbf58476d1ce4e5b9ull;
      h = (h ^ (h >> 31) ^ uint64_t(c.z)) * 0x94d049bb133111ebull;
      return size_t(h ^ (h >> 32));
    }
  };
  const std::vector<gpu::PrimaryHit>& hits_;
  const float cell_;
  std::unordered_map<glm::i64vec3, std::vector<uint32_t>, CellHash> cells_;
};

// An upper bound of max_rgb f_r(wo, wi) cos(wi) over wi at a receiver (brdf.glsl's evalBrdf): the
// Lambertian lobe at most baseColor / pi; GGX's D at most 1 / (pi ax ay), its visibility term at most
// 1 / (4 cos_o cos_i), its Fresnel at most max(1, specular). 0 where the camera sees its back.
float receiverFactorBound(const gpu::PrimaryHit& hit) {
  const gpu::SurfaceRecord& s = hit.surface;
  const float cosO = glm::dot(s.normal, hit.wo);
  if (!(cosO > 0)) return 0.0f;
  const float base = std::max({s.baseColor.x, s.baseColor.y, s.baseColor.z, 1e-30f});
  float bound = base / float(M_PI);
  if (s.metallic > 0 || s.specular > 0) {
    const float fresnel = std::max({1.0f, s.specular, base});
    bound += fresnel / (float(M_PI) * s.alpha.x * s.alpha.y * 4.0f * cosO);
  }
  return bound;
}

// A point light at p (shading normal n) can be a near pair of receiver x only if
// bound(x) cos_p / d^2 > 1 / (pi r^2) (light_pair.glsl's isNearPair): widened by 1e-3, for rounding.
bool mayBeNear(glm::vec3 p, glm::vec3 n, const gpu::PrimaryHit& x, float bound, float radius) {
  const glm::vec3 d = x.surface.position - p;
  const float dist2 = glm::dot(d, d);
  const float cosP = glm::dot(n, d) / std::sqrt(dist2) + 1e-3f;
  return bound * cosP * float(M_PI) * radius * radius > dist2 * (1.0f - 1e-3f);
}

}  // namespace

float NearField::radius(float clampValue) {
  if (!std::isfinite(clampValue) || !(clampValue > 0)) return 0.0f;
  // A white Lambertian receiver facing a light at distance d has f_r G = 1 / (pi d^2): clamped below
  // d = 1 / sqrt(pi c).
  return kReach / std::sqrt(float(M_PI) * clampValue);
}

NearField::NearField(ManyLightFrame& frame, float clampValue, const GatherConfig& gather,
                     const std::vector<Light>& lights, uint32_t slot)
    : frame_(frame), gather_(gather), slot_(slot), radius_(radius(clampValue)) {
  if (radius_ == 0) return;
  frame.runner.flush();  // the primary hits
  const std::vector<gpu::PrimaryHit> hits = downloadRange<gpu::PrimaryHit>(
      frame.stage.ctx, frame.primary.buffer(), size_t(slot) * frame.pixels(), frame.pixels());
  std::vector<float> bound(hits.size());
  for (size_t i = 0; i < hits.size(); ++i) bound[i] = receiverFactorBound(hits[i]);
  // Spheres have no cosine at their centre to rule a pair out: every pair closer than r is a candidate.
  auto candidate = [&](const Light& l, uint32_t pixel) {
    return gather.model.spherical || mayBeNear(l.position, l.normal, hits[pixel], bound[pixel], radius_);
  };
  for (;;) {
    ReceiverGrid grid(hits, radius_);
    size_t count = 0;
    for (const Light& l : lights) grid.forEachNear(l.position, radius_, [&](uint32_t pixel) { count += candidate(l, pixel); });
    if (count <= kMaxCandidates) {
      candidates_.reserve(count);
      for (const Light& l : lights)
        grid.forEachNear(l.position, radius_, [&](uint32_t pixel) {
          if (candidate(l, pixel)) candidates_.push_back({pixel, l.index});
        });
      return;
    }
    radius_ *= 0.9f * float(std::sqrt(double(kMaxCandidates) / double(count)));  // pairs ~ r^2 on surfaces
  }
}

void NearField::gather() {
  if (candidates_.empty()) return;
  StageContext& stage = frame_.stage;
  std::vector<SpecConstant> constants = sceneFeatureConstants(stage.scene);
  addLightModelConstants(gather_.model, constants);
  const Pipeline& pipeline = stage.pipelines.get(passShader(Pass::GatherNear), constants);
  Buffer list = createBufferWith<gpu::NearCandidate>(stage.ctx, candidates_, "near candidates");
  const gpu::LightSelection lights = frame_.lights.range(0, 0);  // its chunk table: any light by index
  frame_.runner.record(passName(Pass::GatherNear), uint64_t(candidates_.size()), [&](VkCommandBuffer cmd) {
    forEachPixelRange(uint32_t(candidates_.size()), [&](uint32_t first, uint32_t count) {
      gpu::NearPush push{};
      push.scene = stage.scene.sceneData.address;
      push.hits = frame_.primary.hits(slot_);
      push.candidates = list.address;
      push.indirect = frame_.indirect.address;
      push.removed = frame_.removed.address;
      push.counters = frame_.counters.address();
      push.lights = lights;
      push.candidateOffset = first;
      push.candidateCount = count;
      push.clampValue = gather_.clampValue;
      push.nearRadius = radius_;
      push.diffuseEmission = gather_.model.diffuseEmission ? 1u : 0u;
      push.seed = gather_.model.seed;
      push.causticsApart = gather_.causticsApart ? 1u : 0u;
      dispatch(cmd, pipeline, count, push, stage.scene.sceneTexels.set());
    });
  });
  frame_.runner.flush();  // before `list` goes
}

void NearField::addTo(nlohmann::json& stats) const {
  const nlohmann::json before = stats.value("near_field", nlohmann::json::object());
  const float radius = std::min(before.value("radius", radius_), radius_);
  stats["near_field"] = {{"radius", radius},
                         {"radius_relative", radius / frame_.stage.scene.data.scale},
                         {"candidates", before.value("candidates", uint64_t(0)) + candidates_.size()},
                         {"pairs", frame_.counters.totals().nearPairs}};
}

}  // namespace manylight
