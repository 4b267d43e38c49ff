// Next-event estimation: pick a light in proportion to its power, or (LIGHT_TREE) a finite light through
// the emitter tree by its importance at the shading point, then a point on it.
#ifndef LIGHTS_GLSL
#define LIGHTS_GLSL
#include "lib/emitter_tree.glsl"
#include "lib/environment.glsl"
#include "lib/scene.glsl"

layout(constant_id = SPEC_LIGHT_TREE) const bool LIGHT_TREE = false;

// Light-type tests that fold to a constant when the scene has one kind of light only (SCENE_FEATURES).
bool isTriangleLight(Light light) {
  if (!sceneHas(SCENE_FEATURE_TRIANGLE_LIGHTS)) return false;
  if (!sceneHas(SCENE_FEATURE_PUNCTUAL_LIGHTS) && !sceneHas(SCENE_FEATURE_ENVIRONMENT)) return true;
  return light.type == LIGHT_TRIANGLE;
}
bool isLightType(Light light, uint type, uint feature) { return sceneHas(feature) && light.type == type; }

uint selectLight(SceneData scene, float u) {
  uint lo = 0u, hi = scene.lightCount - 1u;
  while (lo < hi) {  // first light whose inclusive cdf exceeds u
    uint mid = (lo + hi) / 2u;
    if (fetchLightCdf(mid) > u) hi = mid; else lo = mid + 1u;
  }
  return lo;
}

struct LightChoice {
  uint index;             // in the light list; NO_LIGHT: none can light the point
  bool throughTree;       // else drawn by power, with probability Light.probability
  float treeProbability;  // of drawing it through the tree
};

// The finite lights (first in the list, their cdf ending at finiteLightShare) through the tree, with
// that share of u; the others by power, as without the tree.
LightChoice chooseLight(SceneData scene, LightReceiver r, float u) {
  if (LIGHT_TREE && u < scene.finiteLightShare) {
    EmitterChoice c = sampleEmitterTree(scene, r, min(u / scene.finiteLightShare, 0.99999994));
    return LightChoice(c.light, true, scene.finiteLightShare * c.probability);
  }
  return LightChoice(selectLight(scene, u), false, 0.0);
}

// The probability with which chooseLight picks light `index` (that is `light`) for r.
float lightChoiceProbability(SceneData scene, uint index, Light light, LightReceiver r) {
  bool finite = light.type == LIGHT_TRIANGLE || light.type == LIGHT_POINT || light.type == LIGHT_SPOT;
  if (LIGHT_TREE && finite) return scene.finiteLightShare * emitterTreeProbability(scene, index, r);
  return light.probability;
}

struct LightSample {
  vec3 direction;    // unit, from the shading point toward the light
  float distance;    // INF for directional lights
  vec3 radiance;     // incident radiance (area) or intensity / d^2 (punctual), not yet divided by pdf
  float pdf;         // solid-angle pdf including the light selection; 0 = no contribution
  bool isDelta;      // punctual light: no MIS partner
  vec3 position;     // the sampled point (area and point/spot lights), where a shadow ray ends
  vec3 normal;       // its surface normal (area lights), or 0 for a point in space
};

// KHR_lights_punctual spot falloff, as the extension's reference implementation writes it.
float spotAttenuation(Light light, vec3 towardLight) {
  float scale = 1.0 / max(0.001, light.cosInner - light.cosOuter);
  float cd = dot(light.direction, -towardLight);
  float a = clamp(cd * scale - light.cosOuter * scale, 0.0, 1.0);
  return a * a;
}

// Solid-angle pdf with which NEE would have produced the point y on an emissive triangle from p, given
// the probability `selection` of choosing the triangle.
float triangleLightPdf(float selection, Light light, vec3 p, vec3 y, vec3 lightNormal) {
  vec3 d = y - p;
  float dist2 = dot(d, d);
  float cosLight = abs(dot(lightNormal, d)) * inversesqrt(dist2);
  return cosLight > 0.0 ? selection * dist2 / (light.area * cosLight) : 0.0;
}

LightSample sampleTriangleLight(SceneData scene, Light light, float selection, vec3 p, vec2 u) {
  LightSample ls;
  ls.isDelta = false;
  ls.pdf = 0.0;
  TriangleGeometry tri = fetchTriangle(light.triangle);
  TriangleShading shading = fetchShading(light.triangle);
  float su = sqrt(u.x);
  vec2 bary = vec2(1.0 - su, u.y * su);  // uniform over the triangle
  vec3 y = tri.v0 + bary.x * tri.edge1 + bary.y * tri.edge2;
  vec3 ny = normalize(cross(tri.edge1, tri.edge2));
  ls.position = y;
  ls.normal = ny;
  vec3 d = y - p;
  ls.distance = length(d);
  if (!(ls.distance > 0.0)) return ls;
  ls.direction = d / ls.distance;
  Material material = fetchMaterial(shading.materialIndex);
  ls.radiance = emittedRadiance(scene, material, interpolateTexCoords(shading.vertexIndex, bary),
                                dot(ny, ls.direction) < 0.0);
  ls.pdf = triangleLightPdf(selection, light, p, y, ny);
  return ls;
}

LightSample samplePunctualLight(Light light, float selection, vec3 p) {
  LightSample ls;
  ls.isDelta = true;
  ls.pdf = selection;
  ls.position = light.position;
  ls.normal = vec3(0.0);
  if (isLightType(light, LIGHT_DIRECTIONAL, SCENE_FEATURE_DIRECTIONAL_LIGHTS)) {
    ls.direction = -light.direction;
    ls.distance = INF;
    ls.radiance = light.intensity;  // irradiance on a surface facing the light
    return ls;
  }
  vec3 d = light.position - p;
  float dist2 = dot(d, d);
  ls.distance = sqrt(dist2);
  ls.direction = d / ls.distance;
  ls.radiance = light.intensity / dist2;
  if (isLightType(light, LIGHT_SPOT, SCENE_FEATURE_SPOT_LIGHTS)) ls.radiance *= spotAttenuation(light, ls.direction);
  if (!(dist2 > 0.0)) ls.pdf = 0.0;
  return ls;
}

// A direction from the environment, by its importance; a shadow ray to infinity tests it.
LightSample sampleEnvironmentLight(SceneData scene, Light light, vec2 u) {
  EnvironmentSample es = sampleEnvironment(scene, u);
  LightSample ls;
  ls.isDelta = false;
  ls.direction = es.direction;
  ls.distance = INF;
  ls.radiance = es.radiance;
  ls.pdf = light.probability * es.density;
  ls.position = vec3(0.0);
  ls.normal = vec3(0.0);
  return ls;
}

// The solid-angle pdf with which NEE draws a direction of the environment whose own density (without the
// selection) is `density`: the MIS partner of a BRDF sample that escapes the scene.
float environmentLightPdf(SceneData scene, float density) {
  if (scene.environmentLight == NO_LIGHT) return 0.0;
  return fetchLight(scene.environmentLight).probability * density;
}

// A light sample for r (whose normal only the emitter tree looks at).
LightSample sampleLight(SceneData scene, LightReceiver r, vec3 u) {
  vec3 p = r.position;
  LightChoice choice = chooseLight(scene, r, u.x);
  if (LIGHT_TREE && (choice.index == NO_LIGHT || (choice.throughTree && !(choice.treeProbability > 0.0)))) {
    LightSample none;
    none.pdf = 0.0;
    return none;
  }
  Light light = fetchLight(choice.index);
  float selection = LIGHT_TREE && choice.throughTree ? choice.treeProbability : light.probability;
  if (isTriangleLight(light)) return sampleTriangleLight(scene, light, selection, p, u.yz);
  if (isLightType(light, LIGHT_ENVIRONMENT, SCENE_FEATURE_ENVIRONMENT)) return sampleEnvironmentLight(scene, light, u.yz);
  return samplePunctualLight(light, selection, p);
}

float powerHeuristic(float a, float b) {
  float a2 = a * a;
  return a2 / (a2 + b * b);
}
#endif
