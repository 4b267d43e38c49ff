// Where light paths start: a light chosen in proportion to its power, a point on it and a direction,
// with the flux the path then carries (generate_vpls, trace_caustics).
#ifndef EMISSION_GLSL
#define EMISSION_GLSL
#include "lib/lights.glsl"
#include "lib/random.glsl"

struct EmittedRay {
  vec3 origin;
  vec3 direction;
  vec3 flux;   // Le cos / (pdf_position pdf_direction) / p_select: the power this path carries
  bool valid;
};

vec3 sampleUniformCone(float cosMax, vec2 u) {
  float cosTheta = 1.0 - u.x * (1.0 - cosMax);
  float sinTheta = sqrt(max(0.0, 1.0 - cosTheta * cosTheta));
  float phi = 2.0 * PI * u.y;
  return vec3(sinTheta * cos(phi), sinTheta * sin(phi), cosTheta);
}

vec3 frameToWorld(vec3 n, vec3 local) {
  vec3 t, b;
  basisFromNormal(n, t, b);
  return local.x * t + local.y * b + local.z * n;
}

EmittedRay emitFromTriangle(SceneData scene, Light light, vec4 u) {
  TriangleGeometry tri = fetchTriangle(light.triangle);
  TriangleShading shading = fetchShading(light.triangle);
  Material material = fetchMaterial(shading.materialIndex);
  float su = sqrt(u.x);
  vec2 bary = vec2(1.0 - su, u.y * su);
  vec3 n = normalize(cross(tri.edge1, tri.edge2));
  bool doubleSided = (material.flags & MATERIAL_DOUBLE_SIDED) != 0u;
  float sidePdf = 1.0;
  if (doubleSided) {  // either face, with probability 1/2 each
    sidePdf = 0.5;
    if (u.z < 0.5) n = -n;
    u.z = fract(u.z * 2.0);  // reuse the choice's random number, rescaled
  }
  vec3 local = sampleCosineHemisphere(vec2(u.z, u.w));
  EmittedRay ray;
  ray.direction = frameToWorld(n, local);
  ray.origin = offsetRayOrigin(scene, tri.v0 + bary.x * tri.edge1 + bary.y * tri.edge2, n);
  vec3 Le = emittedRadiance(scene, material, interpolateTexCoords(shading.vertexIndex, bary), true);
  // Le cos / ((1 / A) (cos / pi) sidePdf p_select)
  ray.flux = Le * (PI * light.area / (sidePdf * light.probability));
  ray.valid = local.z > 0.0;
  return ray;
}

// A ray from infinitely far away travelling along `direction`, through a uniform point of the disk of
// `radius` around `center` that faces it, started `behind` before the disk (outside the scene). Its flux
// is the incident radiance (or irradiance) that the caller gives times the disk's area over the pdfs.
EmittedRay emitFromFarAway(vec3 direction, vec3 center, float radius, float behind, vec2 u) {
  vec2 disk = sqrt(u.x) * vec2(cos(2.0 * PI * u.y), sin(2.0 * PI * u.y)) * radius;
  EmittedRay ray;
  ray.direction = direction;
  ray.origin = center - direction * behind + frameToWorld(direction, vec3(disk, 0.0));
  ray.flux = vec3(PI * radius * radius);
  ray.valid = true;
  return ray;
}

// The scene's bounding sphere (a little wider than its bounds' half diagonal, so it holds every surface).
vec3 sceneCenter(SceneData scene) { return 0.5 * (scene.boundsMin + scene.boundsMax); }
float sceneBoundingRadius(SceneData scene) { return 0.5 * length(scene.boundsMax - scene.boundsMin) * 1.001; }

// The environment's light through the disk around `center`: a direction by the map's importance (u.zw),
// travelling away from it; flux L(w) * disk area / (pdf(w) p_select), as lightcuts and Mitsuba emit an
// environment into the scene's bounding sphere.
EmittedRay emitFromEnvironment(SceneData scene, Light light, vec3 center, float radius, vec4 u) {
  EnvironmentSample es = sampleEnvironment(scene, u.zw);
  EmittedRay ray = emitFromFarAway(-es.direction, center, radius, 2.0 * sceneBoundingRadius(scene), u.xy);
  ray.flux *= es.radiance / (es.density * light.probability);
  ray.valid = es.density > 0.0;
  return ray;
}

EmittedRay emitFromPunctual(SceneData scene, Light light, vec4 u) {
  if (isLightType(light, LIGHT_DIRECTIONAL, SCENE_FEATURE_DIRECTIONAL_LIGHTS)) {
    // The disk as wide as the scene's bounding sphere, facing the light, behind the scene.
    float radius = sceneBoundingRadius(scene);
    EmittedRay ray = emitFromFarAway(light.direction, sceneCenter(scene), radius, 2.0 * radius, u.xy);
    ray.flux *= light.intensity / light.probability;
    return ray;
  }
  if (isLightType(light, LIGHT_ENVIRONMENT, SCENE_FEATURE_ENVIRONMENT))
    return emitFromEnvironment(scene, light, sceneCenter(scene), sceneBoundingRadius(scene), u);
  EmittedRay ray;
  ray.valid = true;
  ray.origin = light.position;
  if (isLightType(light, LIGHT_SPOT, SCENE_FEATURE_SPOT_LIGHTS)) {  // uniform inside the outer cone
    ray.direction = frameToWorld(light.direction, sampleUniformCone(light.cosOuter, u.xy));
    float pdf = 1.0 / (2.0 * PI * (1.0 - light.cosOuter));
    ray.flux = light.intensity * (spotAttenuation(light, -ray.direction) / (pdf * light.probability));
  } else {
    float z = 1.0 - 2.0 * u.x;
    float r = sqrt(max(0.0, 1.0 - z * z));
    ray.direction = vec3(r * cos(2.0 * PI * u.y), r * sin(2.0 * PI * u.y), z);
    ray.flux = light.intensity * (4.0 * PI / light.probability);
  }
  return ray;
}

EmittedRay emitFromLight(SceneData scene, inout Rng rng) {
  Light light = fetchLight(selectLight(scene, rngNext(rng)));
  vec4 u = vec4(rngNext2(rng), rngNext2(rng));
  return isTriangleLight(light) ? emitFromTriangle(scene, light, u) : emitFromPunctual(scene, light, u);
}

#endif
