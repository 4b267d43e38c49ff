// Lightcuts' cluster error bound (Walter et al. 2005, section 4.1): an upper bound on what every light of
// a tree node contributes to a receiver, from the node's bounding box, its cone of normals and its sums
// (light_tree_types.h), for the BRDF of brdf.glsl and the clamp of gather_vpls.
#ifndef LIGHT_CUTS_GLSL
#define LIGHT_CUTS_GLSL
#include "lib/brdf.glsl"
#include "many_light/light_pair.glsl"
#include "many_light/light_tree_types.h"

layout(buffer_reference, scalar) readonly buffer LightTreeNodes { LightTreeNode v[]; };

// What bounds f_x(wo, wi) cos_x over every wi, for the receiver's fixed wo (in its shading frame): the
// diffuse lobe by (1 - metallic) baseColor / pi times cos_x (its Fresnel weights are at most 1), the
// specular lobe by F D / (4 cos_o), with the Smith term's 1 / (4 cos_o cos_x (1 + ...)) <=
// 1 / (4 cos_o cos_x), F by fresnelBound and D by ggxBound at the half vector's least angle from the
// normal.
struct ReceiverBound {
  vec3 diffuse;   // times cos_x's bound
  vec3 specular;  // F_max D_max / (4 cos_o), D_max = 1 / (pi alpha_x alpha_y)
  vec3 tail;      // specular alpha_max^4
  vec3 mirror;    // wo reflected about the shading normal
};

// Schlick's F (brdf.glsl: the dielectric's and the metal's, mixed by metallic) for any direction of the
// upper hemisphere on the other side of a fixed one at cos_theta: the two are at most theta + pi / 2
// apart, so v.h >= cos((theta + pi / 2) / 2), and F rises as v.h falls (f90 >= f0).
vec3 fresnelBound(BrdfParams m, float cosTheta) {
  float vh = cos(0.5 * (acos(clamp(cosTheta, 0.0, 1.0)) + 0.5 * PI));
  float t = 1.0 - vh, t5 = t * t * t * t * t;
  vec3 f0 = dielectricF0(m);
  vec3 dielectric = f0 + (vec3(m.specular) - f0) * t5;
  vec3 metal = m.baseColor + (vec3(1.0) - m.baseColor) * t5;
  return mix(dielectric, metal, m.metallic);
}

ReceiverBound receiverBound(VplReceiver r, PrimaryHit x) {
  BrdfParams m = r.surface.brdf;
  ReceiverBound b = ReceiverBound(vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0, 0.0, 1.0));
  if (r.woLocal.z <= 0.0) return b;
  if (!sceneHas(SCENE_FEATURE_SPECULAR_LOBE)) {
    b.diffuse = m.baseColor * INV_PI;
    return b;
  }
  b.diffuse = (1.0 - m.metallic) * m.baseColor * INV_PI;
  b.specular = fresnelBound(m, r.woLocal.z) / (4.0 * PI * m.alpha.x * m.alpha.y * r.woLocal.z);
  float alphaMax = max(m.alpha.x, m.alpha.y);
  b.tail = b.specular * (alphaMax * alphaMax) * (alphaMax * alphaMax);
  b.mirror = reflect(-x.wo, x.surface.normal);
  return b;
}

// GGX's D at a half vector h at angle theta from the normal is 1 / (pi a_x a_y (h_x^2 / a_x^2 + h_y^2 /
// a_y^2 + cos^2)^2) <= D_max min{1, alpha_max^4 / sin^4 theta}. The directions wi of a cone that lie
// at least `phi` from the mirror direction r of wo have half vectors at least phi / 2 from the normal
// (wi is r turned by twice the angle between h and the normal), so peak and tail (D_max's factor and
// its alpha_max^4 multiple, any positive scale) bound the lobe toward that cone.
vec3 ggxBound(vec3 peak, vec3 tail, float phi) {
  float s = sin(0.5 * clamp(phi, 0.0, PI));
  float s2 = s * s;
  return min(peak, tail / max(s2 * s2, 1e-30));  // phi = 0: the peak
}

// a * b, 0 where a is 0 (b may be +inf: a bound at a box that holds the receiver).
vec3 boundProduct(vec3 a, vec3 b) {
  return vec3(a.x > 0.0 ? a.x * b.x : 0.0, a.y > 0.0 ? a.y * b.y : 0.0, a.z > 0.0 ? a.z * b.z : 0.0);
}

// The largest cosine between a unit direction and any direction within `spread` radians of `axis`.
float cosineBound(vec3 direction, vec3 axis, float spread) {
  float angle = acos(clamp(dot(direction, axis), -1.0, 1.0));
  return cos(clamp(angle - spread, 0.0, PI));
}

// A bound on the sum over the node's lights i of Phi_i f_i f_x G min{1, c / max(f_x G)} (every channel),
// unoccluded. With A = f_x cos_x / d^2 at its bound over the box, and cos_p the light's cosine,
//   Phi_i f_i,diffuse min{c, A cos_p} <= diffuse_i min{c, A cos_p^max},
//   Phi_i f_i,specular A cos_p        <= specular_i A.
vec3 clusterBound(LightTreeNode node, PrimaryHit x, ReceiverBound receiver, float clampValue) {
  vec3 p = x.surface.position;
  vec3 center = 0.5 * (node.boundsMin + node.boundsMax);
  float radius = 0.5 * length(node.boundsMax - node.boundsMin);
  vec3 toX = p - center;
  float dist = length(toX);
  // Every direction between the box and x lies within `spread` of the one between their centres.
  float spread = dist > radius ? asin(radius / dist) : PI;
  vec3 direction = dist > 0.0 ? toX / dist : x.surface.normal;
  float coneSpread = node.coneCos <= -1.0 ? PI : acos(clamp(node.coneCos, -1.0, 1.0));
  float cosLight = node.coneCos <= -1.0 || spread >= PI ? 1.0 : cosineBound(direction, node.coneAxis, coneSpread + spread);
  float cosReceiver = spread >= PI ? 1.0 : cosineBound(-direction, x.surface.normal, spread);
  if (cosLight <= 0.0 || cosReceiver <= 0.0) return vec3(0.0);
  vec3 nearest = clamp(p, node.boundsMin, node.boundsMax);
  float dist2 = dot(p - nearest, p - nearest);
  // The least angles between the directions of the box and the mirror directions: at x, toward the box;
  // at the lights, toward x, from their cone of mirror directions.
  float receiverPhi = spread >= PI ? 0.0 : acos(clamp(dot(-direction, receiver.mirror), -1.0, 1.0)) - spread;
  float mirrorSpread = acos(clamp(node.mirrorCos, -1.0, 1.0));
  float lightPhi = spread >= PI ? 0.0 : acos(clamp(dot(direction, node.mirrorAxis), -1.0, 1.0)) - spread - mirrorSpread;
  vec3 receiverSpecular = ggxBound(receiver.specular, receiver.tail, receiverPhi);
  vec3 lightSpecular = ggxBound(node.specularBound, node.specularTail, lightPhi);
  vec3 numerator = receiver.diffuse * cosReceiver + receiverSpecular;
  vec3 a = boundProduct(numerator, vec3(1.0 / dist2));  // +inf inside the box
  vec3 diffuse = boundProduct(node.diffuseBound, min(boundProduct(a, vec3(cosLight)), vec3(clampValue)));
  return diffuse + boundProduct(lightSpecular, a);
}

#endif
