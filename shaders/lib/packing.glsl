// Compact encodings for records that are stored many times over (a light set's lights): unit vectors in
// 32 bits, octahedral (Cigolle et al. 2014, "A Survey of Efficient Representations for Independent Unit
// Vectors"), and the 16-bit scalars of GLSL's packHalf2x16 / packUnorm2x16.
#ifndef PACKING_GLSL
#define PACKING_GLSL

vec2 signNotZero(vec2 v) { return vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0); }

// The unit sphere onto the octahedron |x| + |y| + |z| = 1, its lower half folded over the upper: [-1, 1]^2.
vec2 octEncode(vec3 n) {
  vec2 p = n.xy / (abs(n.x) + abs(n.y) + abs(n.z));
  return n.z >= 0.0 ? p : (1.0 - abs(p.yx)) * signNotZero(p);
}

vec3 octDecode(vec2 e) {
  vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
  float fold = max(-n.z, 0.0);
  n.xy -= fold * signNotZero(n.xy);
  return normalize(n);
}

const float OCT_STEPS = 32767.0;  // snorm16

// How close the grid point `corner` of the cell at `base` decodes to n (a larger dot is closer).
float octCornerDot(vec3 n, vec2 base, vec2 corner) {
  return dot(octDecode(clamp((base + corner) / OCT_STEPS, -1.0, 1.0)), n);
}

// 2 x snorm16. The grid point nearest to octEncode(n) is not always the one that decodes nearest to n:
// of the four around it, keep the best ("precise" octahedral encoding). The worst angle error is then
// about 2e-5 rad. Written out, not looped (the loop budget: docs/lavapipe.md).
uint packDirection(vec3 n) {
  vec2 base = floor(octEncode(n) * OCT_STEPS);
  vec2 best = vec2(0.0);
  float bestDot = octCornerDot(n, base, best);
  float d = octCornerDot(n, base, vec2(1.0, 0.0));
  if (d > bestDot) { bestDot = d; best = vec2(1.0, 0.0); }
  d = octCornerDot(n, base, vec2(0.0, 1.0));
  if (d > bestDot) { bestDot = d; best = vec2(0.0, 1.0); }
  d = octCornerDot(n, base, vec2(1.0, 1.0));
  if (d > bestDot) best = vec2(1.0, 1.0);
  return packSnorm2x16(clamp((base + best) / OCT_STEPS, -1.0, 1.0));
}

vec3 unpackDirection(uint packed) { return octDecode(unpackSnorm2x16(packed)); }

#endif
