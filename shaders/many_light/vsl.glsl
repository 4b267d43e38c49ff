// Virtual spherical lights (Hasan, Krivanek, Walter & Bala 2009): a light-path vertex p whose flux Phi
// is spread over a sphere of radius r around it. Its contribution at a receiver x toward wo is the seed's
// "Light Contribution Updated" formula,
//     V * Phi / (pi r^2) * Int_Omega f_r(x; wo, w) cos(theta_x) f_r(p; incident, -w) cos(theta_p) dw,
// Omega the cone of directions w from x that the sphere subtends, with the paper's simplifying
// assumptions (the seed's "Simplifying Assumptions" slide): visibility, p's normal and p's BRDF constant
// over Omega, taken at the centre p. As r -> 0 the cone's solid angle tends to pi r^2 / d^2 and the
// contribution to the VPL's, Phi f_r(p) f_r(x) G; for x inside the sphere Omega is every direction.
//
// The integral is estimated with 3 S directions, S from each of three strategies, stratified (a rank-1
// lattice in [0,1)^3, randomly shifted per pair) and combined with the balance heuristic (Veach's thesis,
// 1997, section 9.2: the multi-sample estimator with n_i = S samples of each strategy):
//     F = 1/S * sum_{i,j} f(w_ij) / (p_cone(w_ij) + p_x(w_ij) + p_p(w_ij)).
//   p_cone: uniform over the cone (its solid angle 2 pi (1 - cos theta_max)).
//   p_x:    the receiver's BRDF sampler (brdf.glsl: GGX visible normals or cosine) at wo.
//   p_p:    the light's BRDF sampler at its incident direction, mapped to w = -(emitted direction).
// The two lobe samplers are restricted to the cone by rejection: a direction outside it scores zero. Each
// density stays normalised over the hemisphere, so the weights stay exact and F stays unbiased; a sharp
// lobe at either end is sampled where it is sharp, a small cone by the cone sampler.
#ifndef VSL_GLSL
#define VSL_GLSL
#include "lib/brdf.glsl"
#include "lib/random.glsl"
#include "lib/scene.glsl"

struct VslCone {
  vec3 axis;           // unit, from x toward the sphere's centre (x inside: x's shading normal)
  float oneMinusCos;   // 1 - cos(theta_max), computed without cancellation for small cones
  bool inside;         // x inside the sphere: Omega is every direction (those below x add nothing)
};

VslCone vslCone(vec3 toCentre, float dist, vec3 receiverNormal, float radius) {
  VslCone cone;
  cone.inside = dist <= radius;
  if (cone.inside) {
    cone.axis = receiverNormal;
    cone.oneMinusCos = 1.0;  // the hemisphere above x
    return cone;
  }
  float sin2 = (radius / dist) * (radius / dist);
  cone.axis = toCentre;
  cone.oneMinusCos = sin2 / (1.0 + sqrt(max(0.0, 1.0 - sin2)));
  return cone;
}

float vslConeSolidAngle(VslCone cone) { return 2.0 * PI * cone.oneMinusCos; }

bool inVslCone(VslCone cone, vec3 w) {
  vec3 off = w - cone.axis;
  return 0.5 * dot(off, off) <= cone.oneMinusCos;  // 1 - cos, exact for tiny cones
}

vec3 sampleVslCone(VslCone cone, vec2 u) {
  float t = u.x * cone.oneMinusCos;  // 1 - cos(theta), uniform: uniform in solid angle
  float cosTheta = 1.0 - t, sinTheta = sqrt(max(0.0, t * (2.0 - t)));
  float phi = 2.0 * PI * u.y;
  vec3 a, b;
  basisFromNormal(cone.axis, a, b);
  return normalize(sinTheta * cos(phi) * a + sinTheta * sin(phi) * b + cosTheta * cone.axis);
}

// One end of the product: a surface, the direction its lobe is taken from (local), and whether the lobe
// is the diffuse one alone (the "diffuse emission" VPLs).
struct VslEnd {
  Surface surface;
  vec3 fixedLocal;  // receiver: toward the camera; light: toward where its light came from
  bool diffuseOnly;
};

vec3 vslLobe(VslEnd end, vec3 local) {
  return end.diffuseOnly ? evalDiffuseLobe(end.surface.brdf, end.fixedLocal, local)
                         : evalBrdf(end.surface.brdf, end.fixedLocal, local);
}

float vslLobePdf(VslEnd end, vec3 local) {
  if (end.diffuseOnly) return max(local.z, 0.0) * INV_PI;
  return pdfBrdf(end.surface.brdf, end.fixedLocal, local);
}

// A direction sampled from an end's lobe (world space, leaving that end); false when the sampler lost it.
bool sampleVslLobe(VslEnd end, vec3 u, out vec3 world) {
  vec3 local;
  if (end.diffuseOnly) {
    local = sampleCosineHemisphere(u.yz);
  } else {
    BrdfSample s = sampleBrdf(end.surface.brdf, end.fixedLocal, u);
    if (!(s.pdf > 0.0)) return false;
    local = s.wi;
  }
  world = toWorld(end.surface, local);
  return true;
}

// Both integrals over Omega, each divided by pi r^2 (what Phi multiplies):
struct VslIntegral {
  vec3 emitted;   // Int f_r(x) cos_x f_r(p) cos_p dw / (pi r^2): times Phi, the unoccluded contribution
  vec3 receiver;  // Int f_r(x) cos_x cos_p dw / (pi r^2): the sphere's f_r G, which clamping bounds
  uint nonFinite; // directions whose integrand was not finite (left out, counted)
};

// The integrand toward w (unit, from x), without the 1 / (pi r^2): f_r(x) cos_x f_r(p) cos_p, and the
// receiver's part f_r(x) cos_x cos_p. Not above: w is below x's surface or leaves p from behind.
struct VslIntegrand {
  vec3 emitted;
  vec3 receiver;
  vec3 wx, wp;  // w in x's frame, -w in p's
  bool above;
};

VslIntegrand vslIntegrand(VslEnd x, VslEnd p, vec3 w) {
  VslIntegrand f;
  f.wx = toLocal(x.surface, w);
  f.wp = toLocal(p.surface, -w);
  f.above = f.wx.z > 0.0 && f.wp.z > 0.0;
  f.receiver = f.above ? vslLobe(x, f.wx) * (f.wx.z * f.wp.z) : vec3(0.0);
  f.emitted = f.above ? f.receiver * vslLobe(p, f.wp) : vec3(0.0);
  return f;
}

// A rank-1 lattice in [0,1)^3 (the R3 sequence's generator), shifted by `shift`: S points stratified in
// every projection, each uniform on its own, so the estimator is unbiased for any S.
vec3 vslLattice(uint j, vec3 shift) {
  return fract(shift + float(j) * vec3(0.8191725134, 0.6710436067, 0.5497004779));
}

// x: the receiver; p: the light, r its sphere's radius (> 0); samplesPerStrategy = S; seed: per pair.
VslIntegral vslIntegral(VslEnd x, VslEnd p, float radius, uint samplesPerStrategy, uint seed) {
  VslIntegral result = VslIntegral(vec3(0.0), vec3(0.0), 0u);
  vec3 d = p.surface.position - x.surface.position;
  float dist = length(d);
  VslCone cone = vslCone(dist > 0.0 ? d / dist : x.surface.normal, dist, x.surface.normal, radius);
  float conePdf = 1.0 / vslConeSolidAngle(cone);
  Rng rng = Rng(seed);
  vec3 shift = vec3(rngNext(rng), rngNext2(rng));
  for (uint k = 0u; k < 3u * samplesPerStrategy; ++k) {
    uint strategy = k % 3u;
    vec3 u = vslLattice(k / 3u, shift);
    vec3 w;  // from x, toward the sphere
    if (strategy == 0u) {
      w = sampleVslCone(cone, u.xy);
    } else if (strategy == 1u) {
      if (!sampleVslLobe(x, u, w)) continue;
    } else {
      vec3 emittedDirection;
      if (!sampleVslLobe(p, u, emittedDirection)) continue;
      w = -emittedDirection;
    }
    // The cone sampler's own directions are inside by construction (rounding may say otherwise).
    if (strategy != 0u && !cone.inside && !inVslCone(cone, w)) continue;
    VslIntegrand f = vslIntegrand(x, p, w);
    if (!f.above) continue;
    float pdfSum = conePdf + vslLobePdf(x, f.wx) + vslLobePdf(p, f.wp);
    vec3 receiverTerm = f.receiver / pdfSum, emittedTerm = f.emitted / pdfSum;
    if (!isFinite(emittedTerm) || !isFinite(receiverTerm)) {
      result.nonFinite++;
      continue;
    }
    result.emitted += emittedTerm;
    result.receiver += receiverTerm;
  }
  float norm = 1.0 / (float(samplesPerStrategy) * PI * radius * radius);
  result.emitted *= norm;
  result.receiver *= norm;
  return result;
}
#endif
