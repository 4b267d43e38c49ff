// Coverage of alpha-tested surfaces (glTF alphaMode MASK and BLEND), decided per hit during traversal
// (bvh.glsl), so every ray type sees the same cut-outs: camera rays, shadow rays, light paths, shadow
// maps, caustic particles.
#ifndef ALPHA_GLSL
#define ALPHA_GLSL
#include "lib/common.glsl"
#include "lib/random.glsl"
#include "lib/textures.glsl"

// BLEND's threshold at a point: uniform in [0, 1), a hash of the triangle and of the point's cell on it
// (1/4096 of each barycentric coordinate). A fixed function of the surface point rather than a random
// draw per ray, so that a shadow ray and the camera ray reaching the same point agree, and an image's
// samples average a fixed pattern of covered cells whose share is alpha.
float blendThreshold(uint triangle, vec2 barycentric) {
  uvec2 cell = uvec2(clamp(barycentric, 0.0, 1.0) * 4096.0);
  return float(pcgHash(pcgHash(triangle) ^ (cell.x | (cell.y << 16u))) >> 8u) * (1.0 / 16777216.0);
}

// Base colour alpha: the factor's times the texture's times the vertex colour's.
float surfaceAlpha(SceneData scene, Material material, uvec3 vertices, vec2 barycentric) {
  float alpha = material.baseColorFactor.a * textureOr(scene, SCENE_FEATURE_BASE_COLOR_TEXTURE, material.baseColorTexture,
                                                       interpolateTexCoords(vertices, barycentric), true, vec4(1.0)).a;
  if (sceneHas(SCENE_FEATURE_VERTEX_EXTRAS)) {
    vec3 w = vec3(1.0 - barycentric.x - barycentric.y, barycentric);
    alpha *= dot(w, vec3(fetchVertexColor(vertices.x).a, fetchVertexColor(vertices.y).a, fetchVertexColor(vertices.z).a));
  }
  return alpha;
}

// Whether a TRIANGLE_ALPHA_TESTED triangle is cut out at the hit: rays pass through it there.
bool cutOut(SceneData scene, uint triangle, vec2 barycentric) {
  TriangleShading shading = fetchShading(triangle);
  Material material = fetchMaterial(shading.materialIndex);
  float alpha = surfaceAlpha(scene, material, shading.vertexIndex, barycentric);
  if ((material.flags & MATERIAL_ALPHA_MASK) != 0u) return alpha < material.alphaCutoff;
  return alpha <= blendThreshold(triangle, barycentric);
}
#endif
