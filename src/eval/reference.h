// `manylight reference`: the best reference image the program can make in a given time, with its own
// estimated error. Two unbiased candidates are tried for a tenth of the time each (progressive.h): the
// path tracer, and compensated VPLs (unless the scene has an environment light; for scenes the path tracer hardly converges on, such as a light in a
// corner, the mean of independent compensated many-light renders is unbiased too). The one with the lower
// estimated relMSE x seconds renders for the rest of the time, its trial iterations kept. The VPLs see
// each other through shadow rays: shadow maps would bias the reference by their own visibility errors.
#pragma once
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "scene/gpu_scene.h"
#include "render/image.h"
#include "render/render_output.h"
#include "gpu/programs.h"

namespace manylight {

// A reference is "well below" an error it measures when its own estimated relMSE is at most this share.
constexpr double kReferenceErrorShare = 0.1;

// Time, or (the same reference at any speed) iterations of the candidate chosen, its trial's included.
struct ReferenceBudget {
  double seconds = 60;
  std::optional<uint32_t> iterations;
};

struct ReferenceRender {
  Image image;
  std::string args;              // the candidate chosen: "--method pt --spp 16"
  uint32_t iterations = 0;
  uint64_t samplesPerPixel = 0;
  double estimatedRelMse = 0;    // of the image, from its iterations' halves
  double wallMs = 0;
  nlohmann::json candidates = nlohmann::json::array();  // each trial: args, iterations, seconds, estimate
};

// Each trial runs at least kMinEstimateIterations iterations, so that its error is estimated however slow the
// machine is: a time budget may then be overrun.
ReferenceRender renderReference(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t width,
                                uint32_t height, const ReferenceBudget& budget, uint32_t seed,
                                const std::function<void(const std::string&)>& log, const ProgressFn& progress = {});

// An image's own estimated relMSE in its EXR header (references, progressive renders, merges), written
// and read only through these.
inline constexpr const char* kEstimatedRelMseAttribute = "manylight.estimatedRelMse";
std::string formatEstimatedRelMse(double relMse);
std::optional<double> estimatedRelMseOf(const std::map<std::string, std::string>& header);

// The warning `compare` and `sweep` print when a reference's own estimated error (its EXR header's
// manylight.estimatedRelMse) is not well below an error it was used to measure; empty when it is, or when
// the header has no estimate.
std::string referenceWarning(const std::map<std::string, std::string>& referenceHeader, double measuredRelMse);

}  // namespace manylight
