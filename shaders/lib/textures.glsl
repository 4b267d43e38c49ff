// The scene's textures: RGBA8 images in one texel buffer, sampled bilinearly with repeat, and the
// vertices' texture coordinates.
#ifndef TEXTURES_GLSL
#define TEXTURES_GLSL
#include "lib/common.glsl"
#include "lib/scene_texels.glsl"

vec3 srgbToLinear(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

vec4 fetchTexel(Texels texels, TextureInfo info, ivec2 p, bool srgb) {
  ivec2 size = ivec2(info.width, info.height);
  ivec2 wrapped = ((p % size) + size) % size;  // glTF default sampler wrap: REPEAT
  vec4 c = unpackUnorm4x8(texels.v[info.texelOffset + uint(wrapped.y * size.x + wrapped.x)]);
  return srgb ? vec4(srgbToLinear(c.rgb), c.a) : c;
}

// Bilinear, decoding sRGB per texel before filtering (filtering happens in linear space).
vec4 sampleTexture(SceneData scene, uint texture, vec2 uv, bool srgb) {
  TextureInfo info = TextureInfos(scene.textures).v[texture];
  Texels texels = Texels(scene.texels);
  vec2 p = uv * vec2(info.width, info.height) - 0.5;
  vec2 cell = floor(p);
  vec2 f = p - cell;
  ivec2 i = ivec2(cell);
  vec4 c00 = fetchTexel(texels, info, i, srgb);
  vec4 c10 = fetchTexel(texels, info, i + ivec2(1, 0), srgb);
  vec4 c01 = fetchTexel(texels, info, i + ivec2(0, 1), srgb);
  vec4 c11 = fetchTexel(texels, info, i + ivec2(1, 1), srgb);
  return mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y);
}

// `slot` is the texture's SCENE_FEATURE_*_TEXTURE bit: a slot no material of the scene fills is compiled out.
vec4 textureOr(SceneData scene, uint slot, uint texture, vec2 uv, bool srgb, vec4 fallback) {
  if (!sceneHas(slot) || texture == NO_TEXTURE) return fallback;
  return sampleTexture(scene, texture, uv, srgb);
}

vec2 interpolateUv(SceneData scene, uvec3 vi, vec2 bary) {
  return fetchVertexUv(vi.x) * (1.0 - bary.x - bary.y) + fetchVertexUv(vi.y) * bary.x + fetchVertexUv(vi.z) * bary.y;
}

#endif
