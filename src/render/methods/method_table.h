// What the tools run of each method: the sweep's ladders (settings from cheap to costly, a curve each)
// and the bench's cases, all as typed settings or command lines parsed through the one option table.
#pragma once
#include <string>
#include <vector>

#include "render/settings/render_settings.h"

namespace manylight {

// One render of a sweep: a point on a curve.
struct LadderRung {
  std::string curve;  // one curve per method variant: "pt", "vpl clamp=auto", ...
  std::string label;  // the setting on that curve: "64 spp", "4096 VPLs"
  RenderSettings settings;
};

// A sweep ladder, cheapest first on each of its curves, asked for by name (`sweep --methods NAME,...`).
struct MethodLadder {
  std::string name;  // "pt", "vpl", "vpl-compensated", "vsl", "mrcs", "lightcuts", "stochastic-lightcuts"
  std::vector<LadderRung> rungs;
};

const std::vector<MethodLadder>& methodLadders();

struct MethodBenchCase {
  std::string suite;  // "tiny", "standard", "gpu" (bench.cpp describes them)
  std::string name;
  std::string scene;  // file name under scenes/
  std::string args;   // render options, --method and the image's size included
};

const std::vector<MethodBenchCase>& methodBenchCases();

}  // namespace manylight
