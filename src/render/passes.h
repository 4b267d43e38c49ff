// Every pass of a render, by the one name that is its timestamp label, its debug label, its stats key and
// its line in a printed plan; and the shader (pipeline) it runs. Stages, the plan printers and the
// automatic plan's cost model all name passes through this table, so a renamed pass cannot silently
// drop out of one of them.
#pragma once
#include <string>
#include <vector>

#include "gpu/pass_runner.h"

namespace manylight {

enum class Pass {
  TracePaths,          // the path tracer's samples
  TracePrimary,        // camera rays, their first hits and direct light
  TraceCompensation,   // compensation paths from the primary hits
  TraceCaustics,       // light-traced caustics, splatted to the camera
  GenerateVpls,        // light paths, their vertices kept as virtual lights
  GatherRows,          // row-column sampling: every light against the row points
  RenderShadowMaps,    // a depth map per light (or per row point)
  GatherVpls,          // the pixels gather a batch of lights
  GatherCompensation,  // the compensation paths' receivers gather the same lights
  GatherNear,          // row-column sampling's near pairs, gathered exactly
  GatherCuts,          // lightcuts: each pixel's cut of the light tree, refined and gathered
  ResolveImage,        // sums into the image
  AutoPilot,           // the automatic plan's pilot, all of it
};

const char* passName(Pass pass);
// The pipeline (shaders/**/NAME.comp) the pass runs; none for the pilot, which runs others.
const char* passShader(Pass pass);

// The GPU milliseconds of `pass` in a render's timings. A logic_error when no pass of that name ran: a
// cost model reading a pass that is not there is a bug, not a free pass.
double passMilliseconds(const std::vector<PassTiming>& timings, Pass pass);

}  // namespace manylight
