// The scene's shading data read as texels (set 0, bindings 2-5, over the same buffers SceneData points
// to): lavapipe fetches a texel with vector gathers, where its buffer loads go a 32-bit word at a time,
// lane by lane (docs/lavapipe.md); a surface's shading reads ~80 words. Each fetch
// function rebuilds the scene_types.h struct from its words; the texels a caller leaves unused are
// compiled out.
#ifndef SCENE_TEXELS_GLSL
#define SCENE_TEXELS_GLSL
#include "lib/common.glsl"

layout(set = 0, binding = 2) uniform usamplerBuffer shadingWords;     // R32UI: five words a triangle
layout(set = 0, binding = 3) uniform usamplerBuffer vertexTexels;     // RGBA32UI: four texels a vertex
layout(set = 0, binding = 4) uniform usamplerBuffer materialTexels;   // RGBA32UI: eight texels a material
layout(set = 0, binding = 5) uniform usamplerBuffer lightTexels;      // RGBA32UI: four texels a light

TriangleShading fetchShading(uint triangle) {
  int base = int(5u * triangle);
  return TriangleShading(uvec3(texelFetch(shadingWords, base).x, texelFetch(shadingWords, base + 1).x,
                               texelFetch(shadingWords, base + 2).x),
                         texelFetch(shadingWords, base + 3).x, texelFetch(shadingWords, base + 4).x);
}

// The fourth texel (uv1, colour) only where the scene has them: else uv1 0 and colour 1.
uvec4 fetchVertexExtras(uint index) {
  const uint one = 0x3c003c00u;  // packHalf2x16(vec2(1.0))
  return sceneHas(SCENE_FEATURE_VERTEX_EXTRAS) ? texelFetch(vertexTexels, int(4u * index + 3u)) : uvec4(0u, 0u, one, one);
}

Vertex fetchVertex(uint index) {
  int base = int(4u * index);
  vec4 a = uintBitsToFloat(texelFetch(vertexTexels, base));
  vec4 b = uintBitsToFloat(texelFetch(vertexTexels, base + 1));
  vec4 c = uintBitsToFloat(texelFetch(vertexTexels, base + 2));
  uvec4 d = fetchVertexExtras(index);
  return Vertex(a.xyz, vec3(a.w, b.xy), vec4(b.zw, c.xy), c.zw, uintBitsToFloat(d.xy), d.zw);
}

vec2 fetchVertexUv(uint index) { return uintBitsToFloat(texelFetch(vertexTexels, int(4u * index + 2u)).zw); }

vec4 unpackVertexColor(uvec2 halves) { return vec4(unpackHalf2x16(halves.x), unpackHalf2x16(halves.y)); }
vec4 vertexColor(Vertex v) { return unpackVertexColor(v.colorHalves); }
// A vertex's colour alone: its last texel, not the whole vertex.
vec4 fetchVertexColor(uint index) { return unpackVertexColor(fetchVertexExtras(index).zw); }

Material fetchMaterial(uint index) {
  int base = int(8u * index);
  vec4 t0 = uintBitsToFloat(texelFetch(materialTexels, base));
  vec4 t1 = uintBitsToFloat(texelFetch(materialTexels, base + 1));
  vec4 t2 = uintBitsToFloat(texelFetch(materialTexels, base + 2));
  uvec4 t3 = texelFetch(materialTexels, base + 3);
  uvec4 t4 = texelFetch(materialTexels, base + 4);
  uvec4 t5 = texelFetch(materialTexels, base + 5);
  // The last two texels hold what only some scenes read: the alpha cutoff (alpha.glsl), the index and
  // glass (glass.glsl); elsewhere they read as the defaults (ior 1.5, no transmission).
  uvec4 t6 = sceneHas(SCENE_FEATURE_ALPHA | SCENE_FEATURE_IOR | SCENE_FEATURE_TRANSMISSION)
                 ? texelFetch(materialTexels, base + 6)
                 : uvec4(0u, 0u, floatBitsToUint(1.5), NO_TEXTURE);
  vec4 t7 = sceneHas(SCENE_FEATURE_TRANSMISSION) ? uintBitsToFloat(texelFetch(materialTexels, base + 7)) : vec4(0.0);
  return Material(t0, t1.xyz, t1.w, t2.xyz, t2.w, uintBitsToFloat(t3.x), uintBitsToFloat(t3.y),
                  uintBitsToFloat(t3.z), t3.w, t4.x, t4.y, t4.z, t4.w, t5.x, t5.y, t5.z, uintBitsToFloat(t5.w),
                  uintBitsToFloat(t6.x), uintBitsToFloat(t6.y), uintBitsToFloat(t6.z), t6.w, t7.xyz, 0u);
}

Light fetchLight(uint index) {
  int base = int(4u * index);
  uvec4 t0 = texelFetch(lightTexels, base), t1 = texelFetch(lightTexels, base + 1);
  vec4 t2 = uintBitsToFloat(texelFetch(lightTexels, base + 2));
  vec4 t3 = uintBitsToFloat(texelFetch(lightTexels, base + 3));
  return Light(uintBitsToFloat(t0.xyz), t0.w, uintBitsToFloat(t1.xyz), t1.w, t2.xyz, t2.w, t3.x, t3.y, t3.z, t3.w);
}

float fetchLightCdf(uint index) { return uintBitsToFloat(texelFetch(lightTexels, int(4u * index + 3u)).x); }
#endif
