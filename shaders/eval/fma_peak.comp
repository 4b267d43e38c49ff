#version 460
#extension GL_GOOGLE_include_directive : require
// Peak fused multiply-add throughput: eight independent vec4 chains per invocation (enough to hide the
// latency of an FMA on a CPU's vector units, where lavapipe runs each vec4 as four 8-lane vectors), a
// loop whose count and multiplier come from push constants so nothing folds, and a sum written out so
// nothing is dead.
#include "lib/common.glsl"
#include "eval/eval_types.h"
layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { FmaPeakPush pc; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.invocations) return;
  float seed = float(i) * 1e-7;
  vec4 a0 = vec4(seed), a1 = a0 + 0.1, a2 = a0 + 0.2, a3 = a0 + 0.3, a4 = a0 + 0.4, a5 = a0 + 0.5, a6 = a0 + 0.6,
       a7 = a0 + 0.7;
  const vec4 add = vec4(1e-3, 2e-3, 3e-3, 4e-3);
  for (uint k = 0u; k < pc.iterations; ++k) {
    a0 = fma(a0, vec4(pc.multiplier), add);
    a1 = fma(a1, vec4(pc.multiplier), add);
    a2 = fma(a2, vec4(pc.multiplier), add);
    a3 = fma(a3, vec4(pc.multiplier), add);
    a4 = fma(a4, vec4(pc.multiplier), add);
    a5 = fma(a5, vec4(pc.multiplier), add);
    a6 = fma(a6, vec4(pc.multiplier), add);
    a7 = fma(a7, vec4(pc.multiplier), add);
  }
  vec4 sum = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7;
  Floats(pc.results).v[i] = sum.x + sum.y + sum.z + sum.w;
}
