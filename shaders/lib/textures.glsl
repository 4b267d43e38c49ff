// The scene's textures: RGBA8 images in one texel buffer, sampled bilinearly with repeat, and the
// vertices' texture coordinates.
#ifndef TEXTURES_GLSL
#define TEXTURES_GLSL
#include "lib/common.glsl"
#include "lib/scene_texels.glsl"

vec3 srgbToLinear(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

// Both texture coordinate sets of a surface point; each texture reads the one it names.
struct TexCoords {
  vec2 set0;
  vec2 set1;
};

// A texel index wrapped into [0, size) by a TEXTURE_WRAP_* mode.
int wrapTexel(int p, int size, uint mode) {
  if (mode == TEXTURE_WRAP_CLAMP) return clamp(p, 0, size - 1);
  if (mode == TEXTURE_WRAP_MIRROR) {
    int q = ((p % (2 * size)) + 2 * size) % (2 * size);
    return q < size ? q : 2 * size - 1 - q;
  }
  return ((p % size) + size) % size;  // TEXTURE_WRAP_REPEAT, the glTF default
}

vec4 fetchTexel(Texels texels, TextureInfo info, ivec2 p, bool srgb) {
  ivec2 size = ivec2(info.width, info.height);
  ivec2 wrapped = ivec2(wrapTexel(p.x, size.x, info.sampling & 3u),
                        wrapTexel(p.y, size.y, (info.sampling >> TEXTURE_WRAP_V_SHIFT) & 3u));
  vec4 c = unpackUnorm4x8(texels.v[info.texelOffset + uint(wrapped.y * size.x + wrapped.x)]);
  return srgb ? vec4(srgbToLinear(c.rgb), c.a) : c;
}

// The coordinates a texture reads: its set, through its KHR_texture_transform (the identity by default,
// which leaves the coordinates exactly as they are).
vec2 textureCoordinates(TextureInfo info, TexCoords tc) {
  vec3 uv1 = vec3((info.sampling & TEXTURE_TEXCOORD_1) != 0u ? tc.set1 : tc.set0, 1.0);
  return vec2(dot(info.transformRow0, uv1), dot(info.transformRow1, uv1));
}

// Bilinear (or nearest, as the sampler's magFilter asks), decoding sRGB per texel before filtering
// (filtering happens in linear space). There are no mipmaps: a pixel's samples average the texture.
vec4 sampleTexture(SceneData scene, uint texture, TexCoords tc, bool srgb) {
  TextureInfo info = TextureInfos(scene.textures).v[texture];
  Texels texels = Texels(scene.texels);
  vec2 uv = textureCoordinates(info, tc);
  if ((info.sampling & TEXTURE_NEAREST) != 0u)
    return fetchTexel(texels, info, ivec2(floor(uv * vec2(info.width, info.height))), srgb);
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
vec4 textureOr(SceneData scene, uint slot, uint texture, TexCoords tc, bool srgb, vec4 fallback) {
  if (!sceneHas(slot) || texture == NO_TEXTURE) return fallback;
  return sampleTexture(scene, texture, tc, srgb);
}

TexCoords interpolateTexCoords(uvec3 vi, vec2 bary) {
  vec3 w = vec3(1.0 - bary.x - bary.y, bary);
  TexCoords tc;
  tc.set0 = fetchVertexUv(vi.x) * w.x + fetchVertexUv(vi.y) * w.y + fetchVertexUv(vi.z) * w.z;
  tc.set1 = vec2(0.0);
  if (sceneHas(SCENE_FEATURE_VERTEX_EXTRAS))
    tc.set1 = uintBitsToFloat(fetchVertexExtras(vi.x).xy) * w.x + uintBitsToFloat(fetchVertexExtras(vi.y).xy) * w.y +
              uintBitsToFloat(fetchVertexExtras(vi.z).xy) * w.z;
  return tc;
}

#endif
