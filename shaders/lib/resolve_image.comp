#version 460
#extension GL_GOOGLE_include_directive : require
// Accumulated sums -> the mean of the finite samples of each pixel, as linear RGBA. A secondary
// accumulation (VPL light, whose flux is normalised only once the light-path count is known) is scaled
// and added first.
#include "common.glsl"
layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { ResolvePush pc; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.pixelCount) return;
  vec4 sum = Vec4s(pc.accumulation).v[i];
  if (pc.secondary != 0ul) sum.rgb += Vec4s(pc.secondary).v[i].rgb * pc.secondaryScale;
  Vec4s(pc.image).v[i] = vec4(sum.w > 0.0 ? sum.rgb / sum.w : vec3(0.0), 1.0);
}
