#version 460
#extension GL_GOOGLE_include_directive : require
// Instant radiosity, step 1: light paths from the scene's lights (chosen by power), a VPL deposited at
// every surface hit (but glass) with the flux arriving there, continued by BSDF sampling with Russian
// roulette.
// A VPL's emission is its cosine-weighted BRDF lobe (evaluated in gather_vpls), so it stores the
// incident direction and the material, in the light set's compact record (packLight).
#include "lib/accumulate.glsl"
#include "many_light/light_record.glsl"
#include "many_light/emission.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { GenerateVplsPush pc; };

// key: the light's path and bounce, which name it whatever slot the atomic gives it.
void depositVpl(Surface s, vec3 incident, vec3 flux, uint key) {
  uint slot = atomicAdd(Counters(pc.counters).c.vplCount, 1u);
  if (slot < pc.capacity) LightRecords(pc.lights).v[slot] = packLight(s, incident, flux, key);
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  if (local < pc.pathCount && scene.lightCount > 0u) {
    Rng rng = rngCreate(pc.pathOffset + local, 0x7a11u, pc.seed);  // streams apart from the camera's
    EmittedRay ray = emitFromLight(scene, rng);
    vec3 origin = ray.origin, dir = ray.direction, flux = ray.flux;
    vec3 medium = vec3(0.0);
    for (uint bounce = 0u; ray.valid && bounce < pc.maxBounces; ++bounce) {
      Hit hit;
      counts.rays++;
      if (!closestHit(scene, origin, dir, INF, hit)) break;
      flux *= transmittance(medium, hit.t);
      Surface s = loadSurface(scene, hit, origin, dir);
      if (!isFinite(flux)) {
        counts.nonFinite++;
        break;
      }
      chooseGlassOrBrdf(s, rng);
      uint key = (pc.pathOffset + local) * pc.maxBounces + bounce;
      if (isCausticCaster(s.brdf)) key |= LIGHT_KEY_CAUSTIC;  // caustics.h
      // Glass gets no VPL: no gather evaluates a BTDF. The path goes through, and the light it carries
      // to what is seen is a caustic's (trace_caustics).
      if (!s.isGlass) depositVpl(s, -dir, flux, key);
      // Continue the light path: sample the BSDF around the incident direction (importance: the BRDF is
      // reciprocal, glass's transmission is not).
      vec3 wi = toLocal(s, -dir);
      BrdfSample bs = sampleScattering(s, wi, vec3(rngNext(rng), rngNext2(rng)), false);
      if (bs.pdf == 0.0) break;
      vec3 next = toWorld(s, bs.wi);
      if (!sameSideAsGeometry(s, bs.wi, next)) break;
      flux *= bs.weight;
      medium = mediumAfter(s, bs.wi, medium);
      if (bounce + 1u >= pc.rouletteDepth) {
        float survive = min(maxComponent(bs.weight), 0.95);
        if (rngNext(rng) >= survive) break;
        flux /= survive;
      }
      origin = offsetRayOrigin(scene, s.position, leavingNormal(s, next));
      dir = next;
    }
  }
  flushCounts(pc.counters, counts);
}
