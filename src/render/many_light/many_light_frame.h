// What every many-light render holds, built in one place: the pass runner and counters, the stage
// context, the primary hits, the light set, the gather and (where visibility uses them) the shadow maps,
// and the image's three per-pixel sums: direct light, VPL light, and what clamping removed. Each member
// allocates as it is built; one that does not fit throws, and those before it are released.
#pragma once
#include <optional>
#include <vector>

#include "render/many_light/gather.h"
#include "render/many_light/light_set.h"
#include "render/many_light/primary_hits.h"
#include "render/render_output.h"
#include "render/many_light/visibility.h"

namespace manylight {

struct ManyLightFrameConfig {
  Film film;  // the image: the frame, or a window of it
  uint32_t samplesPerPixel = 1;
  uint32_t samplesPerGroup = 1;  // primary hits held at once (ManyLightPlan's)
  LightSetConfig lights;
  GatherConfig gather;
  uint32_t shadowMapSize = 32;
  bool throughNearMirrors = true;  // PrimaryHits' (vpl_types.h: PrimaryHit)
};

struct ManyLightFrame {
  ManyLightFrame(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, const ManyLightFrameConfig& settings);
  ManyLightFrame(const ManyLightFrame&) = delete;
  ManyLightFrame& operator=(const ManyLightFrame&) = delete;

  uint32_t pixels() const { return width * height; }
  const ShadowMaps* shadowMaps() const { return maps ? &*maps : nullptr; }
  // The pixels' primary hits in slot `slot` of the group held, gathering into the image's VPL light.
  GatherTarget pixelTarget(uint32_t slot) const;
  // Waits for the work recorded, resolves direct + fluxScale x VPL light into out.image and fills in
  // the passes, the sample counts and the counters.
  void resolveInto(RenderOutput& out);

  const Film film;
  const uint32_t width, height, samplesPerPixel, samplesPerGroup;  // width x height: the image's (the film's window)
  PassRunner runner;
  CounterBuffer counters;
  StageContext stage;
  PrimaryHits primary;
  LightSet lights;
  LightGather gather;
  std::optional<ShadowMaps> maps;
  Buffer direct, indirect, removed;
  // Row-column sampling's near field (near_field.h), per slot of the group held: > 0, the gathers of that
  // slot's hits leave its pairs out.
  std::vector<float> nearRadius;
};

}  // namespace manylight
