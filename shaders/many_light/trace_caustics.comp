#version 460
#extension GL_GOOGLE_include_directive : require
// Caustics by light tracing (caustics.h). A caustic path ends ... -> z -> x -> camera with z a caustic
// caster (a near-mirror lobe, isCausticCaster) and x, the surface the camera sees, not one. Left to the
// VPLs, that light is the few VPLs on casters, each a narrow, enormous lobe on x, and the compensation
// paths' samples through z, inside z's lobe only rarely. Here it is estimated from the light's side,
// where the lobe is sampled instead of hit by chance: a particle that reaches x from a caster is splatted
// into the pixel that sees x, times the camera's importance. Two kinds of particle split the caustic
// paths between them by where the caster is:
//   directed: the caster z is the light's first hit: particles leave the lights toward the casters'
//     bounding sphere only (most of a light's directions miss every caster), are reflected by z and
//     splatted from the surface they reach;
//   free: z is a later vertex: particles leave the lights in every direction, as generate_vpls' light
//     paths do, and are splatted at every vertex x that follows a caster (other than their first hit).
// The gather (LIGHT_KEY_CAUSTIC) and trace_compensation (leftToCaustics) leave exactly these paths out,
// so every path is counted once.
#include "lib/accumulate.glsl"
#include "lib/integrator.glsl"
#include "many_light/emission.glsl"
#include "many_light/vpl_types.h"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { CausticPush pc; };

// A direction from `from` uniform in the cone around the casters' sphere, with its solid-angle pdf;
// false when `from` lies inside the sphere (every direction may reach a caster). 1 - cos of the cone is
// r^2 / d^2 / (1 + cos): exact for a small, far sphere, where 1 - sqrt(1 - r^2/d^2) would cancel.
bool sampleTowardCasters(vec3 from, vec2 u, out vec3 dir, out float pdf) {
  vec3 toCenter = pc.casterCenter - from;
  float d2 = dot(toCenter, toCenter);
  float sin2 = pc.casterRadius * pc.casterRadius / d2;
  if (!(sin2 < 1.0)) return false;
  float oneMinusCosMax = sin2 / (1.0 + sqrt(1.0 - sin2));
  float oneMinusCos = u.x * oneMinusCosMax;
  float cosTheta = 1.0 - oneMinusCos;
  float sinTheta = sqrt(max(0.0, oneMinusCos * (2.0 - oneMinusCos)));
  float phi = 2.0 * PI * u.y;
  dir = frameToWorld(toCenter * inversesqrt(d2), vec3(sinTheta * cos(phi), sinTheta * sin(phi), cosTheta));
  pdf = 1.0 / (2.0 * PI * oneMinusCosMax);
  return true;
}

// A triangle light's particle: a uniform point, then a direction toward the casters, emitted by the
// face it leaves through (flux: Le |cos| A / (pdf_direction p_select)).
EmittedRay emitFromTriangleTowardCasters(SceneData scene, Light light, vec4 u) {
  TriangleGeometry tri = fetchTriangle(light.triangle);
  float su = sqrt(u.x);
  vec2 bary = vec2(1.0 - su, u.y * su);
  vec3 p = tri.v0 + bary.x * tri.edge1 + bary.y * tri.edge2;
  EmittedRay ray;
  float pdf;
  if (!sampleTowardCasters(p, u.zw, ray.direction, pdf)) return emitFromTriangle(scene, light, u);
  TriangleShading shading = fetchShading(light.triangle);
  vec3 n = normalize(cross(tri.edge1, tri.edge2));
  float cosLight = dot(n, ray.direction);
  bool front = cosLight > 0.0;
  vec3 Le = emittedRadiance(scene, fetchMaterial(shading.materialIndex), interpolateTexCoords(shading.vertexIndex, bary), front);
  ray.origin = offsetRayOrigin(scene, p, front ? n : -n);
  ray.flux = Le * (abs(cosLight) * light.area / (pdf * light.probability));
  ray.valid = maxComponent(ray.flux) > 0.0;
  return ray;
}

EmittedRay emitFromPunctualTowardCasters(SceneData scene, Light light, vec4 u) {
  float behind = 2.0 * sceneBoundingRadius(scene);  // from the casters' centre: outside the scene
  if (isLightType(light, LIGHT_DIRECTIONAL, SCENE_FEATURE_DIRECTIONAL_LIGHTS)) {
    // The disk as wide as the casters' sphere, facing the light, behind the scene's bounding sphere.
    EmittedRay ray = emitFromFarAway(light.direction, pc.casterCenter, pc.casterRadius, behind, u.xy);
    ray.flux *= light.intensity / light.probability;
    return ray;
  }
  if (isLightType(light, LIGHT_ENVIRONMENT, SCENE_FEATURE_ENVIRONMENT))
    return emitFromEnvironment(scene, light, pc.casterCenter, pc.casterRadius, u);
  EmittedRay ray;
  ray.valid = true;
  float pdf;
  if (!sampleTowardCasters(light.position, u.xy, ray.direction, pdf)) return emitFromPunctual(scene, light, u);
  ray.origin = light.position;
  float falloff = isLightType(light, LIGHT_SPOT, SCENE_FEATURE_SPOT_LIGHTS) ? spotAttenuation(light, -ray.direction) : 1.0;
  ray.flux = light.intensity * (falloff / (pdf * light.probability));
  ray.valid = falloff > 0.0;
  return ray;
}

EmittedRay emitTowardCasters(SceneData scene, inout Rng rng) {
  Light light = fetchLight(selectLight(scene, rngNext(rng)));
  vec4 u = vec4(rngNext2(rng), rngNext2(rng));
  return isTriangleLight(light) ? emitFromTriangleTowardCasters(scene, light, u)
                                : emitFromPunctualTowardCasters(scene, light, u);
}

// Splats the particle that reached x (along dir, carrying flux) into the pixel that sees x: the pixel's
// mean radiance (box filter over its image-plane area A) is
//   (1/A) integral L(x -> camera) cos_x / (d^2 cos^3 theta) dA_x,
// and a particle estimates L's integral over x's area as flux f_r (cos_s / cos_g at the incident side:
// shading normals). Returns whether it added anything.
bool splatToCamera(SceneData scene, Surface x, vec3 dir, vec3 flux, inout SampleCounts counts) {
  Camera cam = scene.camera;
  vec3 fromCamera = x.position - cam.position;
  float dist = length(fromCamera);
  vec3 toCamera = -fromCamera / dist;
  float cosOut = dot(toCamera, x.geometricNormal);
  float depth = dot(fromCamera, cam.forward);
  if (!(cosOut > 0.0) || !(depth > 0.0)) return false;
  vec3 wo = toLocal(x, toCamera), wi = toLocal(x, -dir);
  vec3 f = evalBrdf(x.brdf, wo, wi);
  if (maxComponent(f) <= 0.0) return false;
  vec2 screen = vec2(dot(fromCamera, cam.right), dot(fromCamera, cam.up)) / depth;
  vec2 ndc = vec2(screen.x / (cam.tanHalfFovY * cam.aspect), -screen.y / cam.tanHalfFovY);
  uint index;
  if (!imagePixelAt(cam, (ndc + 1.0) * 0.5 * vec2(cam.frameSize), index)) return false;
  counts.rays++;
  if (occluded(scene, offsetRayOrigin(scene, x.position, x.geometricNormal), toCamera, dist)) return false;
  float cosCamera = depth / dist;
  float pixelArea = 4.0 * cam.tanHalfFovY * cam.tanHalfFovY * cam.aspect / float(cam.frameSize.x * cam.frameSize.y);
  float cosIn = dot(-dir, x.geometricNormal);
  vec3 value = flux * f * ((wi.z / cosIn) * cosOut / (dist * dist * cosCamera * cosCamera * cosCamera * pixelArea));
  if (!isFinite(value)) {
    counts.nonFinite++;
    return false;
  }
  atomicAddRgb(pc.direct, index, value * pc.directScale);
  atomicAddRgb(pc.layer, index, value * pc.layerScale);
  return true;
}

// A particle's next direction at s, arriving along dir: a BRDF sample (reciprocal, so sampled around the
// incident direction), its flux's factor f_r cos_s(light side) / pdf with shading normals' adjoint
// correction (Veach 1997, 5.3: bs.weight holds the outgoing side's shading cosine, a particle's flux the
// incident side's geometric one). False when the sample is invalid or points into the surface.
bool scatterParticle(Surface s, vec3 dir, inout Rng rng, out vec3 next, out vec3 factor) {
  vec3 toLight = -dir;
  vec3 wl = toLocal(s, toLight);
  BrdfSample bs = sampleScattering(s, wl, vec3(rngNext(rng), rngNext2(rng)), false);
  if (bs.pdf == 0.0) return false;
  next = toWorld(s, bs.wi);
  float cosOutGeometric = dot(next, s.geometricNormal);
  if (!sameSideAsGeometry(s, bs.wi, next)) return false;  // (through glass, both cosines are negative)
  factor = bs.weight * (wl.z * cosOutGeometric / (dot(toLight, s.geometricNormal) * bs.wi.z));
  return true;
}

// A directed particle: light -> caster z (its first hit) -> x, splatted when x is a non-caster.
uint traceDirectedParticle(SceneData scene, inout Rng rng, inout SampleCounts counts) {
  EmittedRay ray = emitTowardCasters(scene, rng);
  if (!ray.valid) return 0u;
  Hit hit;
  counts.rays++;
  if (!closestHit(scene, ray.origin, ray.direction, INF, hit)) return 0u;
  Surface z = loadSurface(scene, hit, ray.origin, ray.direction);
  chooseGlassOrBrdf(z, rng);
  if (!castsCaustics(z)) return 0u;  // a path of the free particles' or of the VPLs'
  vec3 dir, factor;
  if (!scatterParticle(z, ray.direction, rng, dir, factor)) return 0u;
  vec3 origin = offsetRayOrigin(scene, z.position, leavingNormal(z, dir));
  counts.rays++;
  if (!closestHit(scene, origin, dir, INF, hit)) return 0u;
  factor *= transmittance(mediumAfter(z, toLocal(z, dir), vec3(0.0)), hit.t);
  Surface x = loadSurface(scene, hit, origin, dir);
  chooseGlassOrBrdf(x, rng);
  if (castsCaustics(x)) return 0u;
  return splatToCamera(scene, x, dir, ray.flux * factor, counts) ? 1u : 0u;
}

// A free particle: a light path as generate_vpls traces it (BRDF sampling, Russian roulette), splatted at
// every non-caster vertex that follows a caster which is not its first hit. Returns its splats.
uint traceFreeParticle(SceneData scene, inout Rng rng, inout SampleCounts counts) {
  EmittedRay ray = emitFromLight(scene, rng);
  vec3 origin = ray.origin, dir = ray.direction, flux = ray.flux;
  uint splats = 0u;
  bool afterCaster = false;  // the vertex before this one is a caster (and not the first hit)
  vec3 medium = vec3(0.0);
  for (uint bounce = 0u; ray.valid && bounce < pc.maxBounces; ++bounce) {
    Hit hit;
    counts.rays++;
    if (!closestHit(scene, origin, dir, INF, hit)) break;
    flux *= transmittance(medium, hit.t);
    Surface s = loadSurface(scene, hit, origin, dir);
    chooseGlassOrBrdf(s, rng);
    bool casts = castsCaustics(s);
    if (afterCaster && !casts && splatToCamera(scene, s, dir, flux, counts)) splats++;
    afterCaster = casts && bounce > 0u;
    vec3 next, factor;
    if (!scatterParticle(s, dir, rng, next, factor)) break;
    flux *= factor;
    medium = mediumAfter(s, toLocal(s, next), medium);
    if (bounce + 1u >= pc.rouletteDepth) {
      float survive = min(maxComponent(factor), 0.95);
      if (rngNext(rng) >= survive) break;
      flux /= survive;
    }
    origin = offsetRayOrigin(scene, s.position, leavingNormal(s, next));
    dir = next;
  }
  return splats;
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  uint particles = 0u, splats = 0u;
  if (local < pc.particleCount && scene.lightCount > 0u) {
    Rng rng = rngCreate(pc.particleOffset + local, pc.sampleIndex, pc.seed ^ 0x5ca77e12u);
    particles = 2u;
    splats = traceDirectedParticle(scene, rng, counts) + traceFreeParticle(scene, rng, counts);
  }
  flushCounts(pc.counters, counts);
  particles = subgroupAdd(particles);
  splats = subgroupAdd(splats);
  if (subgroupElect() && particles > 0u) {
    Counters counters = Counters(pc.counters);
    atomicAdd(counters.c.causticParticles, particles);
    if (splats > 0u) atomicAdd(counters.c.causticSplats, splats);
  }
}
