// Surface attributes at a ray hit: position, frames, textured material, emission.
#ifndef SCENE_GLSL
#define SCENE_GLSL
#include "lib/common.glsl"
#include "lib/bvh.glsl"
#include "lib/scene_texels.glsl"
#include "lib/textures.glsl"
#include "lib/brdf.glsl"
#include "lib/glass.glsl"
#include "lib/random.glsl"

// Radiance leaving a point of an emissive triangle toward its front (or either side when double-sided).
vec3 emittedRadiance(SceneData scene, Material material, TexCoords uv, bool frontFacing) {
  if (!frontFacing && (material.flags & MATERIAL_DOUBLE_SIDED) == 0u) return vec3(0.0);
  return material.emission * textureOr(scene, SCENE_FEATURE_EMISSIVE_TEXTURE, material.emissiveTexture, uv, true, vec4(1.0)).rgb;
}

struct Surface {
  vec3 position;
  vec3 geometricNormal;  // unit, on the side the ray came from
  vec3 normal;           // shading frame: normal, anisotropy direction, and their cross product
  vec3 tangent;
  vec3 bitangent;
  vec3 emission;         // radiance emitted back along the ray
  uint lightIndex;
  BrdfParams brdf;
  // Glass (glass.glsl), in scenes with SCENE_FEATURE_TRANSMISSION: the share of the surface that is
  // glass, until chooseGlassOrBrdf picks one part for a path; then isGlass says which.
  float glassShare;
  bool isGlass;
  bool frontFacing;     // the ray met the triangle's front: it enters a closed glass volume
  GlassParams glass;
  vec3 attenuation;     // of the medium inside the glass (Material.attenuation)
};

// scene_types.h's CAUSTIC_MAX_ALPHA: a specular lobe (metal, or a dielectric's coat) narrower than it on
// both axes. Decided per shaded point from the evaluated material, so that the light tracer and the
// compensation paths, which must split the caustic's paths between them exactly, agree on every point.
bool isCausticCaster(BrdfParams m) {
  return (m.metallic > 0.0 || m.specular > 0.0) && max(m.alpha.x, m.alpha.y) < CAUSTIC_MAX_ALPHA;
}

// The same for a surface a path has chosen its part of (chooseGlassOrBrdf): glass casts caustics at any
// roughness, since no VPL is ever left on it (the light paths go through).
bool castsCaustics(Surface s) { return s.isGlass || isCausticCaster(s.brdf); }

vec3 toLocal(Surface s, vec3 w) { return vec3(dot(w, s.tangent), dot(w, s.bitangent), dot(w, s.normal)); }
vec3 toWorld(Surface s, vec3 w) { return w.x * s.tangent + w.y * s.bitangent + w.z * s.normal; }

// The vertex normal tilted by the normal map (glTF 3.9.3: the tangent-space normal, its x and y scaled
// by normalTexture.scale, in the frame of the vertex tangent T, the bitangent cross(N, T) * tangent.w
// and N). Both on the side the vertex normals face.
vec3 mappedNormal(vec3 vertexNormal, vec4 interpolatedTangent, vec3 normalMap, float normalScale) {
  vec3 n = vertexNormal;
  vec3 t = interpolatedTangent.xyz - n * dot(interpolatedTangent.xyz, n), b;
  if (dot(t, t) > 1e-12) {
    t = normalize(t);
    b = cross(n, t) * (interpolatedTangent.w < 0.0 ? -1.0 : 1.0);
  } else {
    basisFromNormal(n, t, b);
  }
  vec3 m = normalMap * 2.0 - 1.0;
  vec3 mapped = m.x * normalScale * t + m.y * normalScale * b + m.z * n;
  // A mapped normal at or below the vertex normal's horizon would shade the surface as if seen from
  // behind: keep its azimuth and lift it to a few degrees above that horizon.
  const float minCos = 0.05;
  float mappedLength = length(mapped);
  if (mappedLength > 0.0 && dot(mapped, n) >= minCos * mappedLength) return mapped / mappedLength;
  vec3 along = mapped - n * dot(mapped, n);
  float alongLength = length(along);
  return alongLength > 0.0 ? minCos * n + sqrt(1.0 - minCos * minCos) * (along / alongLength) : n;
}

// Builds the shading frame around `normal` (the vertex normal, or the normal map's), turned to the side
// that is seen when the vertex normal faces away from it; zero tangents mean "any tangent".
void buildShadingFrame(inout Surface s, vec3 vertexNormal, vec3 normal, vec4 interpolatedTangent, vec2 anisotropyDirection) {
  s.normal = dot(vertexNormal, s.geometricNormal) < 0.0 ? -normal : normal;  // shade the side that is seen
  vec3 t = interpolatedTangent.xyz - s.normal * dot(interpolatedTangent.xyz, s.normal);
  vec3 b;
  if (dot(t, t) > 1e-12) {
    t = normalize(t);
    b = cross(s.normal, t) * (interpolatedTangent.w < 0.0 ? -1.0 : 1.0);
  } else {
    basisFromNormal(s.normal, t, b);
  }
  // KHR_materials_anisotropy: the direction is given in the (t, b) plane.
  s.tangent = normalize(anisotropyDirection.x * t + anisotropyDirection.y * b);
  s.bitangent = cross(s.normal, s.tangent);
}

// The f0 of a dielectric of index ior over the glTF default's (1.5: 0.04), as a factor on the specular
// colour (KHR_materials_specular's f0 = min(f0(ior) specularColor, 1) specular), so the BRDF needs no
// field of its own.
float iorF0Scale(float ior) {
  float r = (ior - 1.0) / (ior + 1.0);
  return r * r / DIELECTRIC_F0;
}

void loadGlass(SceneData scene, Material material, TexCoords uv, bool frontFacing, inout Surface s) {
  float transmission = material.transmission *
      textureOr(scene, SCENE_FEATURE_TRANSMISSION_TEXTURE, material.transmissionTexture, uv, false, vec4(1.0)).r;
  s.glassShare = clamp(transmission, 0.0, 1.0) * (1.0 - s.brdf.metallic);
  s.glass.tint = s.brdf.baseColor;
  s.glass.alpha = s.brdf.alpha;
  s.glass.ior = material.ior;
  // An index of 1 bends nothing: the sheet's model is exact there, and the refraction's is singular.
  s.glass.thin = (material.flags & MATERIAL_THIN_WALLED) != 0u || abs(material.ior - 1.0) < 1e-4;
  s.glass.eta = s.glass.thin ? 1.0 : frontFacing ? material.ior : 1.0 / material.ior;
  s.attenuation = material.attenuation;
}

Surface loadSurface(SceneData scene, Hit hit, vec3 origin, vec3 rayDir) {
  TriangleGeometry tri = fetchTriangle(hit.triangle);  // texels: see bvh.glsl
  TriangleShading shading = fetchShading(hit.triangle);
  Vertex a = fetchVertex(shading.vertexIndex.x);
  Vertex b = fetchVertex(shading.vertexIndex.y);
  Vertex c = fetchVertex(shading.vertexIndex.z);
  vec3 w = vec3(1.0 - hit.barycentric.x - hit.barycentric.y, hit.barycentric);
  TexCoords uv = TexCoords(a.uv * w.x + b.uv * w.y + c.uv * w.z, a.uv1 * w.x + b.uv1 * w.y + c.uv1 * w.z);
  Material material = fetchMaterial(shading.materialIndex);

  Surface s;
  s.position = origin + rayDir * hit.t;
  vec3 ng = normalize(cross(tri.edge1, tri.edge2));
  bool frontFacing = dot(ng, rayDir) < 0.0;
  s.geometricNormal = frontFacing ? ng : -ng;
  s.lightIndex = shading.lightIndex;
  s.emission = shading.lightIndex == NO_LIGHT ? vec3(0.0) : emittedRadiance(scene, material, uv, frontFacing);

  vec4 baseColor = material.baseColorFactor * textureOr(scene, SCENE_FEATURE_BASE_COLOR_TEXTURE, material.baseColorTexture, uv, true, vec4(1.0));
  if (sceneHas(SCENE_FEATURE_VERTEX_EXTRAS))  // COLOR_0 multiplies the base colour
    baseColor *= vertexColor(a) * w.x + vertexColor(b) * w.y + vertexColor(c) * w.z;
  vec4 mr = textureOr(scene, SCENE_FEATURE_METALLIC_ROUGHNESS_TEXTURE, material.metallicRoughnessTexture, uv, false, vec4(1.0));
  float specular = material.specularFactor * textureOr(scene, SCENE_FEATURE_SPECULAR_TEXTURE, material.specularTexture, uv, false, vec4(1.0)).a;
  vec3 specularColor = material.specularColor * textureOr(scene, SCENE_FEATURE_SPECULAR_COLOR_TEXTURE, material.specularColorTexture, uv, true, vec4(1.0)).rgb;
  // Without anisotropy the lobe is isotropic, so the frame's tangent may be any: the vertex tangent.
  vec2 anisoDir = vec2(1.0, 0.0);
  float anisotropy = 0.0;
  if (sceneHas(SCENE_FEATURE_ANISOTROPY)) {
    vec3 aniso = textureOr(scene, SCENE_FEATURE_ANISOTROPY_TEXTURE, material.anisotropyTexture, uv, false,
                           vec4(1.0, 0.5, 1.0, 1.0)).rgb;
    anisoDir = normalize(aniso.rg * 2.0 - 1.0 + vec2(1e-9, 0.0));
    float cr = cos(material.anisotropyRotation), sr = sin(material.anisotropyRotation);
    anisoDir = vec2(cr * anisoDir.x - sr * anisoDir.y, sr * anisoDir.x + cr * anisoDir.y);
    anisotropy = clamp(material.anisotropyStrength * aniso.b, 0.0, 1.0);
  }

  vec4 tangent = a.tangent * w.x + b.tangent * w.y + c.tangent * w.z;
  // Vertex normals of length zero mean "flat": the loader writes them for a primitive without NORMAL.
  vec3 interpolatedNormal = a.normal * w.x + b.normal * w.y + c.normal * w.z;
  float normalLength = length(interpolatedNormal);
  vec3 vertexNormal = normalLength > 1e-8 ? interpolatedNormal / normalLength : ng;
  vec3 normal = vertexNormal;
  if (sceneHas(SCENE_FEATURE_NORMAL_TEXTURE) && material.normalTexture != NO_TEXTURE)
    normal = mappedNormal(vertexNormal, tangent, sampleTexture(scene, material.normalTexture, uv, false).xyz,
                          material.normalScale);
  buildShadingFrame(s, vertexNormal, normal, tangent, anisoDir);
  s.brdf.baseColor = baseColor.rgb;
  s.brdf.metallic = clamp(material.metallic * mr.b, 0.0, 1.0);
  s.brdf.alpha = alphaFromRoughness(clamp(material.roughness * mr.g, 0.0, 1.0), anisotropy);
  s.brdf.specular = specular;
  s.brdf.specularColor = sceneHas(SCENE_FEATURE_IOR) ? specularColor * iorF0Scale(material.ior) : specularColor;
  s.glassShare = 0.0;
  s.isGlass = false;
  s.frontFacing = frontFacing;
  if (sceneHas(SCENE_FEATURE_TRANSMISSION)) loadGlass(scene, material, uv, frontFacing, s);
  return s;
}

// ---- the scattering a path sees at a surface: its glass or its BRDF ------------------------------

// glTF's dielectric is mix(BRDF base, glass, transmission), and the whole mix(dielectric, metal,
// metallic); a path takes the glass with probability glassShare = transmission (1 - metallic), else the
// rest, whose BRDF is that of metallic' = metallic / (1 - glassShare): each part weighted by the
// probability of choosing it, the sum stays unbiased. `u` is drawn only where both parts exist, so a
// scene without glass keeps its random streams.
void chooseGlassOrBrdf(inout Surface s, inout Rng rng) {
  if (!sceneHas(SCENE_FEATURE_TRANSMISSION) || !(s.glassShare > 0.0)) return;
  bool glass = s.glassShare >= 1.0 || rngNext(rng) < s.glassShare;
  if (glass) s.isGlass = true;
  else s.brdf.metallic = min(s.brdf.metallic / (1.0 - s.glassShare), 1.0);
  s.glassShare = 0.0;
}

vec3 evalScattering(Surface s, vec3 wo, vec3 wi, bool radiance) {
  return s.isGlass ? evalGlass(s.glass, wo, wi, radiance) : evalBrdf(s.brdf, wo, wi);
}

float pdfScattering(Surface s, vec3 wo, vec3 wi) {
  return s.isGlass ? pdfGlass(s.glass, wo, wi) : pdfBrdf(s.brdf, wo, wi);
}

BrdfSample sampleScattering(Surface s, vec3 wo, vec3 u, bool radiance) {
  return s.isGlass ? sampleGlass(s.glass, wo, u, radiance) : sampleBrdf(s.brdf, wo, u);
}

// A scattered direction the shading frame and the geometry agree on the side of (a shading normal may
// send a sample through the surface it belongs to).
bool sameSideAsGeometry(Surface s, vec3 wiLocal, vec3 wiWorld) {
  return wiLocal.z > 0.0 ? dot(wiWorld, s.geometricNormal) > 0.0 : dot(wiWorld, s.geometricNormal) < 0.0;
}

// The normal on the side a scattered ray leaves by: where its origin is offset to.
vec3 leavingNormal(Surface s, vec3 wiWorld) {
  return dot(wiWorld, s.geometricNormal) >= 0.0 ? s.geometricNormal : -s.geometricNormal;
}

// The absorption coefficient of the medium a ray is in after scattering at s: the glass's inside when it
// refracted into a closed volume, none when it refracted out, unchanged by a reflection or a thin sheet.
vec3 mediumAfter(Surface s, vec3 wiLocal, vec3 current) {
  if (!sceneHas(SCENE_FEATURE_TRANSMISSION) || !s.isGlass || s.glass.thin || wiLocal.z > 0.0) return current;
  return s.frontFacing ? s.attenuation : vec3(0.0);
}

// What a segment of length t through that medium lets through.
vec3 transmittance(vec3 attenuation, float t) {
  if (!sceneHas(SCENE_FEATURE_TRANSMISSION)) return vec3(1.0);
  return exp(-attenuation * t);
}

// Surfaces stored between passes (VPLs, primary hits) keep the frame and the evaluated material.
SurfaceRecord toRecord(Surface s) {
  return SurfaceRecord(s.position, s.geometricNormal, s.normal, s.tangent, s.brdf.baseColor, s.brdf.metallic,
                       s.brdf.alpha, s.brdf.specular, s.brdf.specularColor);
}

Surface fromRecord(SurfaceRecord r) {
  Surface s;
  s.position = r.position;
  s.geometricNormal = r.geometricNormal;
  s.normal = r.normal;
  s.tangent = r.tangent;
  s.bitangent = cross(r.normal, r.tangent);
  s.emission = vec3(0.0);
  s.lightIndex = NO_LIGHT;
  s.brdf = BrdfParams(r.baseColor, r.metallic, r.alpha, r.specular, r.specularColor);
  s.glassShare = 0.0;  // records are never glass (chooseGlassOrBrdf)
  s.isGlass = false;
  s.frontFacing = true;
  return s;
}
#endif
