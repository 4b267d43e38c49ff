#version 460
#extension GL_GOOGLE_include_directive : require
// Accumulated sums -> the mean of the finite samples of each pixel, as linear RGBA. A secondary
// accumulation (VPL light, whose flux is normalised only once the light-path count is known, and whose
// sample count may differ from the direct light's) is scaled to a mean by the host and added after.
#include "lib/common.glsl"
layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { ResolvePush pc; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.pixelCount) return;
  vec4 sum = Vec4s(pc.accumulation).v[i];
  vec3 mean = sum.w > 0.0 ? sum.rgb / sum.w : vec3(0.0);
  if (pc.secondary != 0ul) mean += Vec4s(pc.secondary).v[i].rgb * pc.secondaryScale;
  Vec4s(pc.image).v[i] = vec4(mean, 1.0);
}
