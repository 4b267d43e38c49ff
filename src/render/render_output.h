// What every method's render returns: the image and the measurements that go into --stats.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <nlohmann/json.hpp>
#include <vector>

#include "render/image.h"
#include "gpu/pass_runner.h"

namespace manylight {

struct RenderOutput {
  Image image;
  std::vector<PassTiming> passes;
  uint64_t samplesPerPixel = 0;
  uint64_t nonFiniteSamples = 0;  // dropped from the image, never written into it
  uint64_t negativeSamples = 0;
  uint64_t raysTraced = 0;
  double wallMs = 0;
  uint64_t submissions = 0;  // queue submissions during the render (runMethod counts them)
  uint64_t hostWaits = 0;    // ... and host waits for the device
  nlohmann::json methodStats = nlohmann::json::object();  // what only this method measures
  nlohmann::json counters = nlohmann::json::object();     // every render counter, by group (render_types.h)
  std::map<std::string, Image> layers;                    // named parts of the image (e.g. "compensation")
};

// Called between submissions with the finished fraction in [0, 1] and the stage the render is in.
using ProgressFn = std::function<void(double fraction, const std::string& stage)>;

}  // namespace manylight
