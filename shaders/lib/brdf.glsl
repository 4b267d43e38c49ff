// The one BRDF of the renderer: glTF 2.0 metallic-roughness (specification, appendix B) with
// KHR_materials_specular and KHR_materials_anisotropy. Everything here works in the shading frame:
// z = shading normal, x = anisotropy direction (the tangent when there is no anisotropy).
//   f = mix(dielectric, metal, metallic)
//   dielectric = (1 - F_d(n.v)) (1 - F_d(n.l)) * baseColor / pi + F_d(v.h) * D * V
//   F_d = Schlick(f0 = min(0.04 * specularColor, 1) * specular, f90 = specular)
//   metal = Schlick(f0 = baseColor, f90 = 1) * D * V
// D: anisotropic GGX; V: height-correlated Smith, including the 1 / (4 |n.l| |n.v|).
// One deliberate departure from appendix B: the spec weights the diffuse base by 1 - F_d(v.h) of the
// diffuse direction's half vector, which gains energy at grazing angles (brdf_probe measured a white
// dielectric reflecting 1.24 at 89.5 degrees). Weighting by the macro-surface Fresnel of both directions
// keeps the albedo <= 1 at every roughness and angle, stays reciprocal (VPLs trace light the other way),
// and is still pure Lambert for specularFactor 0.
#ifndef BRDF_GLSL
#define BRDF_GLSL
#include "lib/common.glsl"

// GGX alpha never goes below this: alpha = 0 is a delta lobe that neither NEE nor VPLs can evaluate, and
// D ~ 1 / alpha^2 would overflow float. 1e-3 keeps a near-mirror (peak D ~ 3e5) finite.
const float ALPHA_MIN = 1e-3;
// Dielectric f0 at normal incidence for IOR 1.5, as the glTF spec fixes it.
const float DIELECTRIC_F0 = 0.04;

struct BrdfParams {
  vec3 baseColor;
  float metallic;
  vec2 alpha;        // GGX alpha along x (anisotropy direction) and y
  float specular;    // KHR_materials_specular specularFactor (1 = glTF default, 0 = pure Lambert)
  vec3 specularColor;
};

// roughness -> (alpha_x, alpha_y) per KHR_materials_anisotropy: alpha_t = mix(alpha, 1, strength^2).
vec2 alphaFromRoughness(float roughness, float anisotropyStrength) {
  float alpha = max(roughness * roughness, ALPHA_MIN);
  return vec2(mix(alpha, 1.0, anisotropyStrength * anisotropyStrength), alpha);
}

float ggxD(vec3 h, vec2 alpha) {
  vec3 s = vec3(h.x / alpha.x, h.y / alpha.y, h.z);
  float d = dot(s, s);
  return 1.0 / (PI * alpha.x * alpha.y * d * d);
}

// Smith Lambda for anisotropic GGX (Heitz 2014, eq. 86).
float smithLambda(vec3 w, vec2 alpha) {
  float a2tan2 = (alpha.x * alpha.x * w.x * w.x + alpha.y * alpha.y * w.y * w.y) / max(w.z * w.z, 1e-12);
  return 0.5 * (-1.0 + sqrt(1.0 + a2tan2));
}

vec3 schlick(vec3 f0, vec3 f90, float cosTheta) {
  float m = clamp(1.0 - cosTheta, 0.0, 1.0);
  float m2 = m * m;
  return f0 + (f90 - f0) * (m2 * m2 * m);
}

vec3 dielectricF0(BrdfParams m) { return min(DIELECTRIC_F0 * m.specularColor, vec3(1.0)) * m.specular; }

// The Lambertian base of f_r alone: what a "diffuse-only" VPL keeps of its BRDF.
vec3 evalDiffuseLobe(BrdfParams m, vec3 wo, vec3 wi) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return vec3(0.0);
  // A scene without a specular lobe has specular = metallic = 0 everywhere: no Fresnel weight.
  if (!sceneHas(SCENE_FEATURE_SPECULAR_LOBE)) return m.baseColor * INV_PI;
  vec3 f0 = dielectricF0(m), f90 = vec3(m.specular);
  vec3 diffuseWeight = (1.0 - schlick(f0, f90, wo.z)) * (1.0 - schlick(f0, f90, wi.z));
  return (1.0 - m.metallic) * diffuseWeight * m.baseColor * INV_PI;
}

// f_r(wo, wi), without the cosine. Zero unless both directions are above the surface.
vec3 evalBrdf(BrdfParams m, vec3 wo, vec3 wi) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return vec3(0.0);
  countFlops(sceneHas(SCENE_FEATURE_SPECULAR_LOBE) ? FLOPS_BRDF_GLOSSY : FLOPS_BRDF_LAMBERT);
  if (!sceneHas(SCENE_FEATURE_SPECULAR_LOBE)) return evalDiffuseLobe(m, wo, wi);
  vec3 h = normalize(wo + wi);
  float vDotH = max(dot(wo, h), 0.0);
  float visibility = 1.0 / (4.0 * wo.z * wi.z * (1.0 + smithLambda(wo, m.alpha) + smithLambda(wi, m.alpha)));
  float specular = ggxD(h, m.alpha) * visibility;
  vec3 dielectricSpecular = schlick(dielectricF0(m), vec3(m.specular), vDotH) * specular;
  vec3 metal = schlick(m.baseColor, vec3(1.0), vDotH) * specular;
  return evalDiffuseLobe(m, wo, wi) + mix(dielectricSpecular, metal, m.metallic);
}

// Probability of choosing the specular lobe: its expected share of the reflected energy at wo.
float specularLobeProbability(BrdfParams m, vec3 wo) {
  if (!sceneHas(SCENE_FEATURE_SPECULAR_LOBE)) return 0.0;
  float fresnel = maxComponent(schlick(dielectricF0(m), vec3(m.specular), wo.z));
  float specularWeight = mix(fresnel, 1.0, m.metallic);
  float diffuseWeight = (1.0 - m.metallic) * (1.0 - fresnel) * luminance(m.baseColor);
  float total = specularWeight + diffuseWeight;
  return total > 0.0 ? specularWeight / total : 0.5;
}

// Visible-normal pdf of wi (Heitz 2018): D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 wo.z).
float pdfGgxVndf(vec3 wo, vec3 wi, vec2 alpha) {
  vec3 h = normalize(wo + wi);
  return ggxD(h, alpha) / (4.0 * wo.z * (1.0 + smithLambda(wo, alpha)));
}

float pdfBrdf(BrdfParams m, vec3 wo, vec3 wi) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return 0.0;
  if (!sceneHas(SCENE_FEATURE_SPECULAR_LOBE)) return wi.z * INV_PI;
  float pSpecular = specularLobeProbability(m, wo);
  return pSpecular * pdfGgxVndf(wo, wi, m.alpha) + (1.0 - pSpecular) * wi.z * INV_PI;
}

// Heitz 2018, "Sampling the GGX Distribution of Visible Normals", listing 1.
vec3 sampleGgxVndf(vec3 wo, vec2 alpha, vec2 u) {
  vec3 vh = normalize(vec3(alpha.x * wo.x, alpha.y * wo.y, wo.z));
  float lenSq = vh.x * vh.x + vh.y * vh.y;
  vec3 t1 = lenSq > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(lenSq) : vec3(1.0, 0.0, 0.0);
  vec3 t2 = cross(vh, t1);
  float r = sqrt(u.x);
  float phi = 2.0 * PI * u.y;
  float p1 = r * cos(phi);
  float p2 = r * sin(phi);
  float s = 0.5 * (1.0 + vh.z);
  p2 = (1.0 - s) * sqrt(max(1.0 - p1 * p1, 0.0)) + s * p2;
  vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  return normalize(vec3(alpha.x * nh.x, alpha.y * nh.y, max(1e-6, nh.z)));
}

vec3 sampleCosineHemisphere(vec2 u) {
  float r = sqrt(u.x);
  float phi = 2.0 * PI * u.y;
  return vec3(r * cos(phi), r * sin(phi), sqrt(max(0.0, 1.0 - u.x)));
}

struct BrdfSample {
  vec3 wi;
  float pdf;     // solid-angle pdf of the whole mixture, 0 when the sample is invalid
  vec3 weight;   // f * cos / pdf
};

// u.x picks the lobe, u.yz sample it.
BrdfSample sampleBrdf(BrdfParams m, vec3 wo, vec3 u) {
  BrdfSample s;
  s.pdf = 0.0;
  s.weight = vec3(0.0);
  s.wi = vec3(0.0, 0.0, 1.0);
  if (wo.z <= 0.0) return s;
  float pSpecular = specularLobeProbability(m, wo);
  if (u.x < pSpecular) {
    vec3 h = sampleGgxVndf(wo, m.alpha, u.yz);
    s.wi = reflect(-wo, h);
  } else {
    s.wi = sampleCosineHemisphere(u.yz);
  }
  if (s.wi.z <= 0.0) return s;
  s.pdf = pdfBrdf(m, wo, s.wi);
  if (!(s.pdf > 0.0)) {
    s.pdf = 0.0;
    return s;
  }
  s.weight = evalBrdf(m, wo, s.wi) * s.wi.z / s.pdf;
  return s;
}
#endif
