// The compensation stages (Kollig & Keller 2004, the seed's "compensation"): what clamping removed,
// added back by path tracing. From each primary hit, trace_compensation follows paths whose vertices
// (weighted by the path's throughput and 1 - w1) become receivers; gather_compensation has the receivers
// gather the same lights through the same maps as the pixels, and adds their light to their pixels. The
// sum with the clamped image is unbiased (with the Caustics stage's light where it takes the caustics).
// Works on a ManyLightFrame, which must outlive it.
#pragma once
#include <nlohmann/json.hpp>

#include "render/many_light/many_light_frame.h"

namespace manylight {

class Compensation {
 public:
  // Receiver slots per compensation path, on average, and at most in all (one 128 MiB buffer). Most
  // paths end after one segment and leave none; an overflow is counted and reported (it loses energy).
  static constexpr uint32_t kReceiversPerPath = 2;

  // directWeight: the direct light's pixel samples per gathering sample (CompensationPush).
  // causticsApart: the light of caustics is the Caustics stage's, so the paths leave it out.
  Compensation(ManyLightFrame& frame, uint32_t pathsPerHit, bool causticsApart, float clampValue, uint32_t seed,
               float directWeight = 1.0f);

  // trace_compensation from pixel sample `sample`, whose primary hits are in the frame's slot `slot`: its
  // receivers are appended. Waits twice (the receiver count sizes the gathers).
  void tracePaths(uint32_t sample, uint32_t slot);
  // gather_compensation: every receiver held gathers `batch` (the frame's shadow maps are its maps).
  void gatherReceivers(const gpu::LightSelection& batch);
  // Once a group of samples has gathered every light: its receivers are done, their slots free.
  void releaseReceivers() { receiversUsed_ = 0; }

  // The compensation term alone, per pixel: read before the frame resolves (which overwrites the counts).
  Image layer(float fluxScale);
  // The layer into out.layers["compensation"] and what the paths did into out.methodStats["compensation"]
  // (energy_share: of out.image, which must be resolved).
  void addTo(RenderOutput& out, Image layer) const;

 private:
  ManyLightFrame& frame_;
  const uint32_t pathsPerHit_, seed_;
  const bool causticsApart_;
  const float clampValue_;
  const float directWeight_;
  uint32_t receiverCapacity_ = 0, receiversUsed_ = 0;
  uint64_t receiverOverflow_ = 0;
  Buffer receivers_, direct_, vpl_;  // direct_: the term's direct part; vpl_: its VPL part
};

}  // namespace manylight
