#include "render/passes.h"

#include <stdexcept>

namespace manylight {

const char* passName(Pass pass) {
  switch (pass) {
    case Pass::TracePaths: return "trace_paths";
    case Pass::TracePrimary: return "trace_primary";
    case Pass::TraceCompensation: return "trace_compensation";
    case Pass::TraceCaustics: return "trace_caustics";
    case Pass::GenerateVpls: return "generate_vpls";
    case Pass::GatherRows: return "gather_rows";
    case Pass::RenderShadowMaps: return "render_shadow_maps";
    case Pass::GatherVpls: return "gather_vpls";
    case Pass::GatherCompensation: return "gather_compensation";
    case Pass::GatherNear: return "gather_near";
    case Pass::GatherCuts: return "gather_cuts";
    case Pass::ResolveImage: return "resolve_image";
    case Pass::AutoPilot: return "auto_pilot";
  }
  throw std::logic_error("a pass without a name");
}

const char* passShader(Pass pass) {
  switch (pass) {
    case Pass::GatherCompensation: return "gather_vpls";  // the same gather, into weighted receivers
    case Pass::AutoPilot: throw std::logic_error("auto_pilot runs other passes, no shader of its own");
    default: return passName(pass);
  }
}

double passMilliseconds(const std::vector<PassTiming>& timings, Pass pass) {
  for (const PassTiming& t : timings)
    if (t.name == passName(pass)) return t.gpuMs;
  throw std::logic_error(std::string("no pass ") + passName(pass) + " in the render's timings");
}

}  // namespace manylight
