// The light list the shaders sample: emissive triangles, punctual lights and the environment (last), each
// with a selection probability proportional to its estimated emitted power.
#pragma once
#include <span>
#include <vector>

#include "scene/scene.h"

namespace manylight {

// `orderedTriangles` / `shading` are in BVH order; each emissive triangle's shading.lightIndex is set.
std::vector<gpu::Light> buildLightList(const Scene& scene, std::span<const gpu::TriangleGeometry> orderedTriangles,
                                       std::span<gpu::TriangleShading> shading);

}  // namespace manylight
