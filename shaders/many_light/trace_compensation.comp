#version 460
#extension GL_GOOGLE_include_directive : require
// Clamping compensation (Kollig & Keller 2004; Křivánek, "What's missing?"): the energy clamping removes,
//     L_w' = ∫ L_r(y -> x) f_r(x) cos(theta) (1 - w1(x, y)) d omega,  w1 = min{1, c / max_rgb(G f_r(x))},
// estimated by BRDF sampling at x. A path whose w1 is 1 contributes nothing and stops there (most do,
// after one segment). Otherwise the radiance reflected at y toward x is estimated by the same estimator:
// direct light by NEE (added here), clamped VPL light (y becomes a Receiver, gathered with the VPLs), and
// compensation at y (the path goes on). The sum over all three is unbiased whatever c is. With
// causticsApart, the caustic paths are trace_caustics' (leftToCaustics), and a pixel seen in near mirrors
// carries the casters' light itself (carriesCasterLight).
#include "lib/accumulate.glsl"
#include "lib/integrator.glsl"
#include "many_light/light_record.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { CompensationPush pc; };
layout(buffer_reference, scalar) writeonly buffer Receivers { Receiver v[]; };

// Paths end at a w1 of 1; this bound only keeps the loop budget (65535 iterations per invocation) safe.
const uint MAX_SEGMENTS = 64u;

struct PathCounts {
  uint paths;
  uint firstSegmentEnds;
  uint segments;
};

// A first segment from a pixel hit whose gather left the casters' lights out (leavesCausticsOut) that
// ends on a caster y. Seen directly, x's path is then a caustic path whatever follows (y's light,
// gathered or sampled, and its continuation): trace_caustics adds all of those, so the path ends there,
// adding nothing (leftToCaustics). Seen in mirrors, x's path carries all of that light (w1 = 0: its
// gather took none of it; carriesCasterLight).
bool reachesLeftOutCaster(uint segment, bool xLeavesCausticsOut, Surface y) {
  return segment == 0u && xLeavesCausticsOut && castsCaustics(y);
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  uint pixel = pc.pixelOffset + local;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  PathCounts paths = PathCounts(0u, 0u, 0u);
  PrimaryHit x = PrimaryHits(pc.hits).v[min(pixel, pc.pixelOffset + pc.pixelCount - 1u)];
  if (local < pc.pixelCount && x.valid != HIT_NONE) {
    vec3 added = vec3(0.0);
    for (uint j = 0u; j < pc.pathsPerHit; ++j) {
      Rng rng = rngCreate(pixelStreamKey(scene.camera, pixel), pc.sampleIndex * pc.pathsPerHit + j, pc.seed ^ 0xc0ffee11u);
      Surface s = fromRecord(x.surface);
      const bool xLeavesCausticsOut = pc.causticsApart != 0u && leavesCausticsOut(x);
      const bool xSeenDirectly = x.valid == HIT_SEEN_DIRECTLY;
      vec3 wo = toLocal(s, x.wo);
      vec3 throughput = x.weight / float(pc.pathsPerHit);
      paths.paths++;
      uint traced = 0u;
      vec3 medium = vec3(0.0);  // the glass the path is inside (glass.glsl), none outside
      for (uint segment = 0u; segment < MAX_SEGMENTS; ++segment) {
        BrdfSample bs = sampleScattering(s, wo, vec3(rngNext(rng), rngNext2(rng)), true);
        if (bs.pdf == 0.0) break;
        vec3 dir = toWorld(s, bs.wi);
        if (!sameSideAsGeometry(s, bs.wi, dir)) break;
        vec3 origin = offsetRayOrigin(scene, s.position, leavingNormal(s, dir));
        medium = mediumAfter(s, bs.wi, medium);
        Hit hit;
        counts.rays++;
        traced++;
        if (!closestHit(scene, origin, dir, INF, hit)) {
          if (s.isGlass) added += throughput * bs.weight * environmentReached(scene, dir, bs.pdf);
          break;
        }
        Surface y = loadSurface(scene, hit, origin, dir);
        chooseGlassOrBrdf(y, rng);
        const bool casterLeftOut = reachesLeftOutCaster(segment, xLeavesCausticsOut, y);
        if (casterLeftOut && xSeenDirectly) break;  // leftToCaustics
        float cosY = dot(y.normal, -dir);
        if (cosY <= 0.0) break;
        // The same w1 the gather applied to a VPL at y: G f_r(x) with G = cos_x cos_y / d^2. Seen in
        // mirrors: carriesCasterLight (w1 = 0). Glass holds no VPL and gathers none, and the gather's
        // shadow rays stop at it: a segment from or to glass carries light the gather never took (w1 = 0).
        float w1 = 0.0;
        if (!casterLeftOut && !s.isGlass && !y.isGlass) {
          vec3 fG = evalBrdf(s.brdf, wo, bs.wi) * (bs.wi.z * cosY / (hit.t * hit.t));
          w1 = min(1.0, pc.clampValue / maxComponent(fG));
        }
        if (!(w1 < 1.0)) break;  // nothing was clamped here: no residual to add
        vec3 step = (1.0 - w1) * bs.weight * transmittance(medium, hit.t);
        throughput *= step;
        // Glass's smooth lobe leaves light samples all fireflies: what its sample reaches counts too (MIS).
        if (s.isGlass) added += throughput * emissionReached(scene, y, origin, receiverOf(s), bs.pdf);
        // Russian roulette on the step's weight keeps long chains (corners) unbiased and short.
        float survive = min(maxComponent(step), 1.0);
        if (survive < 1.0) {
          if (rngNext(rng) >= survive) break;
          throughput /= survive;
        }
        vec3 woY = toLocal(y, -dir);
        added += throughput * estimateDirect(scene, y, woY, y.isGlass, rng, counts.rays);
        if (!y.isGlass) {  // glass gathers no VPL light: the path goes on through it
          uint slot = atomicAdd(Counters(pc.counters).c.receiverCount, 1u);
          if (slot < pc.capacity) {
            Receivers(pc.receivers).v[slot] = Receiver(PrimaryHit(toRecord(y), -dir, HIT_SEEN_INDIRECTLY, throughput), pixel);
          }
        }
        s = y;
        wo = woY;
      }
      paths.segments += traced;
      if (traced <= 1u) paths.firstSegmentEnds++;
    }
    if (isFinite(added)) {
      Vec4s(pc.direct).v[pixel].rgb += added * pc.directWeight;
      Vec4s(pc.compensation).v[pixel].rgb += added;
    } else {
      counts.nonFinite++;
    }
  }
  flushCounts(pc.counters, counts);
  uint p = subgroupAdd(paths.paths), f = subgroupAdd(paths.firstSegmentEnds), g = subgroupAdd(paths.segments);
  if (subgroupElect() && p > 0u) {
    Counters counters = Counters(pc.counters);
    atomicAdd(counters.c.compensationPaths, p);
    atomicAdd(counters.c.compensationFirstSegmentEnds, f);
    atomicAdd(counters.c.compensationSegments, g);
  }
}
