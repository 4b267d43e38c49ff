#version 460
#extension GL_GOOGLE_include_directive : require
// Accumulated sums -> the mean of the finite samples of each pixel, as linear RGBA.
#include "common.glsl"
layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { ResolvePush pc; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.pixelCount) return;
  vec4 sum = Vec4s(pc.accumulation).v[i];
  Vec4s(pc.image).v[i] = vec4(sum.w > 0.0 ? sum.rgb / sum.w : vec3(0.0), 1.0);
}
