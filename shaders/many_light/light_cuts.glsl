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
// specular lobe by D_max / (4 cos_o) with D_max = 1 / (pi alpha_x alpha_y), F <= 1 and the Smith term's
// 1 / (4 cos_o cos_x (1 + ...)) <= 1 / (4 cos_o cos_x).
struct ReceiverBound {
  vec3 diffuse;    // times cos_x's bound
  float specular;  // alone
};

ReceiverBound receiverBound(VplReceiver r) {
  BrdfParams m = r.surface.brdf;
  if (r.woLocal.z <= 0.0) return ReceiverBound(vec3(0.0), 0.0);
  if (!sceneHas(SCENE_FEATURE_SPECULAR_LOBE)) return ReceiverBound(m.baseColor * INV_PI, 0.0);
  return ReceiverBound((1.0 - m.metallic) * m.baseColor * INV_PI, 1.0 / (4.0 * PI * m.alpha.x * m.alpha.y * r.woLocal.z));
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
  vec3 numerator = receiver.diffuse * cosReceiver + vec3(receiver.specular);
  vec3 a = boundProduct(numerator, vec3(1.0 / dist2));  // +inf inside the box
  vec3 diffuse = boundProduct(node.diffuseBound, min(boundProduct(a, vec3(cosLight)), vec3(clampValue)));
  return diffuse + boundProduct(node.specularBound, a);
}

#endif
