// Glass: the transmitting part of glTF's dielectric (KHR_materials_transmission, _ior, _volume), a
// rough dielectric interface (Walter, Marschner, Li & Torrance 2007, with the visible-normal sampling of
// brdf.glsl) of GGX alpha from the material's roughness, the exact unpolarised Fresnel term of its index,
// transmission tinted by the base colour. Like the BRDF it works in the shading frame of the side the
// ray arrives from (z toward that side); a direction with z < 0 is transmitted.
//   closed volume (thicknessFactor > 0): refraction between the outside (index 1) and the inside
//     (index ior), entering where the ray meets the front face; the medium inside absorbs by
//     Material.attenuation (the integrators apply it over the path's segments inside).
//   thin-walled: a sheet that lets light through unbent, the reflection lobe mirrored to the far side,
//     weighted by 1 - F instead of F (a rough sheet blurs what is behind it as a rough mirror blurs its
//     reflection).
// Radiance carried across a refracting interface is scaled by 1 / eta^2 (eta: the far side's index over
// the near side's); importance (light paths) is not (Veach 1997, 5.2). A path through a closed object
// crosses twice, so the factors cancel there.
#ifndef GLASS_GLSL
#define GLASS_GLSL
#include "lib/brdf.glsl"

struct GlassParams {
  vec3 tint;     // the base colour, times what goes through
  vec2 alpha;    // GGX, as the BRDF's
  float eta;     // the far side's index over the near side's (1 for a thin sheet)
  float ior;     // the material's index, for a thin sheet's Fresnel term
  bool thin;
};

// Fresnel reflectance of an unpolarised ray meeting an interface at cos(theta) = cosIncident from the
// side where the index is 1 / eta times the far side's; 1 past the critical angle.
float fresnelDielectric(float cosIncident, float eta) {
  float c = clamp(cosIncident, 0.0, 1.0);
  float sin2Transmitted = (1.0 - c * c) / (eta * eta);
  if (sin2Transmitted >= 1.0) return 1.0;
  float cosTransmitted = sqrt(1.0 - sin2Transmitted);
  float parallel = (eta * c - cosTransmitted) / (eta * c + cosTransmitted);
  float perpendicular = (c - eta * cosTransmitted) / (c + eta * cosTransmitted);
  return 0.5 * (parallel * parallel + perpendicular * perpendicular);
}

float glassFresnel(GlassParams g, float cosIncident) { return fresnelDielectric(cosIncident, g.thin ? g.ior : g.eta); }

// A thin sheet's transmitted direction, mirrored back above the surface: where the reflection lobe is evaluated.
vec3 mirrorBelow(vec3 w) { return vec3(w.x, w.y, -w.z); }

// A refraction wo -> wi (wi below) through the microfacet normal h on wo's side, with what its BTDF and
// pdf share: wo.h, wi.h, the transmitted share 1 - F, and (wi.h + wo.h / eta)^2 of dwi / dh.
struct Refraction {
  vec3 h;
  float oh;
  float ih;
  float transmitted;
  float denom2;
};

// False where no microfacet normal refracts wo into wi.
bool refractionOf(GlassParams g, vec3 wo, vec3 wi, out Refraction r) {
  r.h = normalize(wo + g.eta * wi);
  if (r.h.z < 0.0) r.h = -r.h;
  r.oh = dot(wo, r.h);
  r.ih = dot(wi, r.h);
  if (r.oh <= 0.0 || r.ih >= 0.0) return false;
  r.transmitted = 1.0 - fresnelDielectric(r.oh, g.eta);
  float denom = r.ih + r.oh / g.eta;
  r.denom2 = denom * denom;
  return true;
}

float smithG2(vec3 wo, vec3 wi, vec2 alpha) { return 1.0 / (1.0 + smithLambda(wo, alpha) + smithLambda(wi, alpha)); }

// f(wo, wi), without the cosine; `radiance` is false for light paths (importance).
vec3 evalGlass(GlassParams g, vec3 wo, vec3 wi, bool radiance) {
  if (wo.z <= 0.0 || wi.z == 0.0) return vec3(0.0);
  if (wi.z > 0.0) {
    vec3 h = normalize(wo + wi);
    float F = glassFresnel(g, dot(wo, h));
    return vec3(F * ggxD(h, g.alpha) * smithG2(wo, wi, g.alpha) / (4.0 * wo.z * wi.z));
  }
  if (g.thin) {
    vec3 m = mirrorBelow(wi);
    vec3 h = normalize(wo + m);
    float T = 1.0 - glassFresnel(g, dot(wo, h));
    return g.tint * (T * ggxD(h, g.alpha) * smithG2(wo, m, g.alpha) / (4.0 * wo.z * m.z));
  }
  Refraction r;
  if (!refractionOf(g, wo, wi, r)) return vec3(0.0);
  float ft = r.transmitted * ggxD(r.h, g.alpha) * smithG2(wo, wi, g.alpha) * abs(r.ih * r.oh / (wo.z * wi.z * r.denom2));
  return g.tint * (radiance ? ft / (g.eta * g.eta) : ft);
}

float pdfGlass(GlassParams g, vec3 wo, vec3 wi) {
  if (wo.z <= 0.0 || wi.z == 0.0) return 0.0;
  if (wi.z > 0.0 || g.thin) {
    vec3 m = wi.z > 0.0 ? wi : mirrorBelow(wi);
    vec3 h = normalize(wo + m);
    float F = glassFresnel(g, dot(wo, h));
    return pdfGgxVndf(wo, m, g.alpha) * (wi.z > 0.0 ? F : 1.0 - F);
  }
  Refraction r;
  if (!refractionOf(g, wo, wi, r)) return 0.0;
  // The visible normals' density D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo.z, times dh / dwi.
  float visibleNormals = ggxD(r.h, g.alpha) * r.oh / (wo.z * (1.0 + smithLambda(wo, g.alpha)));
  return r.transmitted * visibleNormals * abs(r.ih) / r.denom2;
}

// A visible normal h, then reflection with probability F(wo.h), else transmission. The weight is
// f |cos| / pdf: G2 / G1(wo) times the tint (and 1 / eta^2 for radiance) through.
BrdfSample sampleGlass(GlassParams g, vec3 wo, vec3 u, bool radiance) {
  BrdfSample s;
  s.pdf = 0.0;
  s.weight = vec3(0.0);
  s.wi = vec3(0.0, 0.0, 1.0);
  if (wo.z <= 0.0) return s;
  vec3 h = sampleGgxVndf(wo, g.alpha, u.yz);
  float F = glassFresnel(g, dot(wo, h));
  if (u.x < F) {
    s.wi = reflect(-wo, h);
    if (s.wi.z <= 0.0) return s;
  } else if (g.thin) {
    vec3 m = reflect(-wo, h);
    if (m.z <= 0.0) return s;
    s.wi = mirrorBelow(m);
  } else {
    s.wi = refract(-wo, h, 1.0 / g.eta);
    if (s.wi == vec3(0.0) || s.wi.z >= 0.0) return s;
  }
  s.pdf = pdfGlass(g, wo, s.wi);
  if (!(s.pdf > 0.0)) {
    s.pdf = 0.0;
    return s;
  }
  s.weight = evalGlass(g, wo, s.wi, radiance) * abs(s.wi.z) / s.pdf;
  return s;
}
#endif
