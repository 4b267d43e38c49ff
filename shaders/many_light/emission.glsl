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

EmittedRay emitFromPunctual(SceneData scene, Light light, vec4 u) {
  EmittedRay ray;
  ray.valid = true;
  if (isLightType(light, LIGHT_DIRECTIONAL, SCENE_FEATURE_DIRECTIONAL_LIGHTS)) {
    // A disk as wide as the scene's bounding sphere, facing the light, behind the scene.
    vec3 center = 0.5 * (scene.boundsMin + scene.boundsMax);
    float radius = 0.5 * length(scene.boundsMax - scene.boundsMin) * 1.001;
    vec2 disk = sqrt(u.x) * vec2(cos(2.0 * PI * u.y), sin(2.0 * PI * u.y)) * radius;
    ray.direction = light.direction;
    ray.origin = center - light.direction * (2.0 * radius) + frameToWorld(light.direction, vec3(disk, 0.0));
    ray.flux = light.intensity * (PI * radius * radius / light.probability);
    return ray;
  }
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
