// The environment light (scene/environment.h): radiance by direction, and directions drawn by its
// importance (luminance x sin theta over the equirectangular map, a row then a column by their cdfs).
#ifndef ENVIRONMENT_GLSL
#define ENVIRONMENT_GLSL
#include "lib/common.glsl"

layout(buffer_reference, scalar) readonly buffer EnvironmentRef { EnvironmentMap map; };

bool hasEnvironment(SceneData scene) { return sceneHas(SCENE_FEATURE_ENVIRONMENT) && scene.environment != 0ul; }

EnvironmentMap fetchEnvironment(SceneData scene) { return EnvironmentRef(scene.environment).map; }

// The map's direction of a world direction: turned back by the environment's rotation about +Y.
vec3 toEnvironment(EnvironmentMap env, vec3 d) {
  return vec3(env.rotationCos * d.x - env.rotationSin * d.z, d.y, env.rotationSin * d.x + env.rotationCos * d.z);
}
vec3 fromEnvironment(EnvironmentMap env, vec3 d) {
  return vec3(env.rotationCos * d.x + env.rotationSin * d.z, d.y, -env.rotationSin * d.x + env.rotationCos * d.z);
}

// Mitsuba 3's mapping: u = atan2(d.x, -d.z) / 2pi mod 1, v = acos(d.y) / pi.
uvec2 environmentTexel(EnvironmentMap env, vec3 mapDir) {
  float u = atan(mapDir.x, -mapDir.z) * (0.5 * INV_PI);
  u -= floor(u);
  float v = acos(clamp(mapDir.y, -1.0, 1.0)) * INV_PI;
  return min(uvec2(vec2(u * float(env.width), v * float(env.height))), uvec2(env.width - 1u, env.height - 1u));
}

vec4 environmentTexelValue(EnvironmentMap env, uvec2 texel) { return Vec4s(env.texels).v[texel.y * env.width + texel.x]; }

// Solid-angle density of drawing mapDir, given its texel's probability.
float environmentDensity(EnvironmentMap env, float texelProbability, vec3 mapDir) {
  float sinTheta = sqrt(max(0.0, 1.0 - mapDir.y * mapDir.y));
  if (!(sinTheta > 0.0)) return 0.0;
  return texelProbability * float(env.width * env.height) / (2.0 * PI * PI * sinTheta);
}

// The radiance arriving from world direction `dir` (unit), with the density sampleEnvironment draws it
// with (not including the light's selection).
vec3 environmentRadiance(SceneData scene, vec3 dir, out float density) {
  EnvironmentMap env = fetchEnvironment(scene);
  vec3 mapDir = toEnvironment(env, dir);
  vec4 texel = environmentTexelValue(env, environmentTexel(env, mapDir));
  density = environmentDensity(env, texel.w, mapDir);
  return texel.rgb;
}

// The first index in [first, first + count) whose inclusive cdf exceeds u.
uint searchCdf(Floats cdf, uint first, uint count, float u) {
  uint lo = first, hi = first + count - 1u;
  while (lo < hi) {
    uint mid = (lo + hi) / 2u;
    if (cdf.v[mid] > u) hi = mid; else lo = mid + 1u;
  }
  return lo;
}

// Where u falls inside entry i of an inclusive cdf, in [0, 1).
float withinCdfEntry(Floats cdf, uint first, uint i, float u) {
  float below = i > first ? cdf.v[i - 1u] : 0.0;
  float width = cdf.v[i] - below;
  return width > 0.0 ? clamp((u - below) / width, 0.0, 0.99999994) : 0.5;
}

struct EnvironmentSample {
  vec3 direction;  // world, unit
  vec3 radiance;
  float density;   // solid angle, the light's selection not included; 0 = none
};

EnvironmentSample sampleEnvironment(SceneData scene, vec2 u) {
  EnvironmentMap env = fetchEnvironment(scene);
  Floats rows = Floats(env.rowCdf), columns = Floats(env.columnCdf);
  uint row = searchCdf(rows, 0u, env.height, u.x);
  float v = (float(row) + withinCdfEntry(rows, 0u, row, u.x)) / float(env.height);
  uint first = row * env.width;
  uint column = searchCdf(columns, first, env.width, u.y) - first;
  float uu = (float(column) + withinCdfEntry(columns, first, first + column, u.y)) / float(env.width);
  float phi = 2.0 * PI * uu, theta = PI * v;
  vec3 mapDir = vec3(sin(theta) * sin(phi), cos(theta), -sin(theta) * cos(phi));
  vec4 texel = environmentTexelValue(env, uvec2(column, row));
  EnvironmentSample s;
  s.direction = fromEnvironment(env, mapDir);
  s.radiance = texel.rgb;
  s.density = environmentDensity(env, texel.w, mapDir);
  return s;
}
#endif
