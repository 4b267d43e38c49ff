// The light list the shaders sample: emissive triangles, point and spot lights, directional lights and
// the environment (last), each with a selection probability proportional to its estimated emitted power.
// The finite lights (triangles, points, spots) come first: the emitter tree's range (emitter_tree.h).
#pragma once
#include <span>
#include <vector>

#include "scene/scene.h"

namespace manylight {

// `orderedTriangles` / `shading` are in BVH order; each emissive triangle's shading.lightIndex is set.
std::vector<gpu::Light> buildLightList(const Scene& scene, std::span<const gpu::TriangleGeometry> orderedTriangles,
                                       std::span<gpu::TriangleShading> shading);

// The share of the finite lights' (emissive triangles', point and spot lights') estimated power that the
// brightest 1 % of them (at least one) carry: near 1 where a few lights hold nearly all of it, as power
// sampling already finds them (the path tracer's --light-sampler auto).
float brightestLightsShare(const Scene& scene);
// ... of any powers (those not above 0 left out; 0 for none).
float brightestShareOf(std::vector<float> power);

}  // namespace manylight
