// Extensions, buffer-reference views of the shared structs, and constants used by every pass.
#ifndef COMMON_GLSL
#define COMMON_GLSL
#extension GL_EXT_scalar_block_layout : require
#extension GL_EXT_buffer_reference2 : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "lib/scene_types.h"
#include "lib/render_types.h"

// The scene's features (scene_types.h): code for a feature the scene lacks is compiled out when the
// host specialises the pipeline; unspecialised (the probes), every feature is there.
layout(constant_id = SPEC_SCENE_FEATURES) const uint SCENE_FEATURES = 524287u;  // SCENE_FEATURES_ALL
bool sceneHas(uint feature) { return (SCENE_FEATURES & feature) != 0u; }

// The invocation's counted floating-point operations (render_types.h: SPEC_COUNT_WORK); flushCounts
// adds them to the render's counters. Compiled out unless the host turns counting on.
layout(constant_id = SPEC_COUNT_WORK) const bool COUNT_WORK = false;
uint countedFlops = 0u;
void countFlops(uint flops) {
  if (COUNT_WORK) countedFlops += flops;
}

layout(buffer_reference, scalar) readonly buffer SceneRef { SceneData data; };
layout(buffer_reference, scalar) readonly buffer TextureInfos { TextureInfo v[]; };
layout(buffer_reference, scalar) readonly buffer Texels { uint v[]; };
layout(buffer_reference, scalar) buffer Vec4s { vec4 v[]; };
layout(buffer_reference, scalar) buffer Uints { uint v[]; };
layout(buffer_reference, scalar) buffer Floats { float v[]; };
layout(buffer_reference, scalar) buffer Counters { RenderCounters c; };

const float PI = 3.14159265358979323846;
const float INV_PI = 0.31830988618379067154;
const float INF = 1.0 / 0.0;

float maxComponent(vec3 v) { return max(v.x, max(v.y, v.z)); }
float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }
bool isFinite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

// Orthonormal basis around n (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
void basisFromNormal(vec3 n, out vec3 t, out vec3 b) {
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float c = n.x * n.y * a;
  t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
  b = vec3(c, s + n.y * n.y * a, -n.y);
}
#endif
