// The prelude of every header whose structs cross the host/shader boundary (scene_types.h,
// render_types.h, and one per method: pt/pt_types.h, vpl/vpl_types.h, eval/eval_types.h). Each is
// included by C++ (namespace gpu, glm types) and by GLSL (scalar block layout), so a layout is never
// written twice. Rules: only 4- and 8-byte scalars, vec2/3/4 of floats, uvec of uints; 8-byte members
// first or at 8-byte offsets. Every struct's size is asserted on the C++ side (GPU_SIZE).
#ifndef MANYLIGHT_SHARED_PRELUDE_H
#define MANYLIGHT_SHARED_PRELUDE_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace gpu {
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using uvec2 = glm::uvec2;
using uvec3 = glm::uvec3;
using uint = uint32_t;
using DeviceAddress = uint64_t;
}  // namespace gpu
#define GPU_NAMESPACE_BEGIN namespace gpu {
#define GPU_NAMESPACE_END }
#define GPU_CONST static constexpr uint32_t
#define GPU_CONST_F static constexpr float
#define GPU_SIZE(type, bytes) static_assert(sizeof(type) == (bytes), #type " layout changed: update shaders");
#else
#define GPU_NAMESPACE_BEGIN
#define GPU_NAMESPACE_END
#define DeviceAddress uint64_t
#define GPU_CONST const uint
#define GPU_CONST_F const float
#define GPU_SIZE(type, bytes)
#endif

#endif
