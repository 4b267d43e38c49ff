#version 460
#extension GL_GOOGLE_include_directive : require
// Numerical checks of brdf.glsl, run by the tests: energy (directional albedo), pdf normalisation, and a
// histogram of sampled directions against the pdf integrated over the same bins (chi-square on the host).
#include "lib/brdf.glsl"
#include "lib/glass.glsl"
#include "lib/random.glsl"
#include "eval/eval_types.h"
layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { BrdfProbePush pc; };
layout(buffer_reference, scalar) readonly buffer ProbeInputs { BrdfProbeInput v[]; };
layout(buffer_reference, scalar) buffer ProbeOutputs { BrdfProbeOutput v[]; };

BrdfParams probeMaterial(BrdfProbeInput probe) {
  BrdfParams m;
  m.baseColor = probe.baseColor;
  m.metallic = probe.metallic;
  m.alpha = alphaFromRoughness(probe.roughness, probe.anisotropyStrength);
  m.specular = probe.specularFactor;
  m.specularColor = vec3(1.0);
  return m;
}

GlassParams probeGlass(BrdfProbeInput probe) {
  GlassParams g;
  g.tint = probe.baseColor;
  g.alpha = alphaFromRoughness(probe.roughness, probe.anisotropyStrength);
  g.thin = probe.kind == BRDF_PROBE_THIN_GLASS;
  g.eta = g.thin ? 1.0 : probe.eta;
  g.ior = probe.eta;
  return g;
}

BrdfSample probeSample(BrdfProbeInput probe, vec3 u) {
  if (probe.kind == BRDF_PROBE_BRDF) return sampleBrdf(probeMaterial(probe), probe.wo, u);
  return sampleGlass(probeGlass(probe), probe.wo, u, false);
}

float probePdf(BrdfProbeInput probe, vec3 w) {
  if (probe.kind == BRDF_PROBE_BRDF) return pdfBrdf(probeMaterial(probe), probe.wo, w);
  return pdfGlass(probeGlass(probe), probe.wo, w);
}

// f |cos|: the BRDF's is zero below the surface.
vec3 probeValue(BrdfProbeInput probe, vec3 w) {
  if (probe.kind == BRDF_PROBE_BRDF) return evalBrdf(probeMaterial(probe), probe.wo, w) * max(w.z, 0.0);
  return evalGlass(probeGlass(probe), probe.wo, w, false) * abs(w.z);
}

vec3 uniformSphere(vec2 u) {
  float z = 1.0 - 2.0 * u.x;
  float r = sqrt(max(0.0, 1.0 - z * z));
  float phi = 2.0 * PI * u.y;
  return vec3(r * cos(phi), r * sin(phi), z);
}

// Bins: cos(theta) in BRDF_HIST_THETA equal steps over (0, 1], phi in BRDF_HIST_PHI equal steps.
uint directionBin(vec3 w) {
  uint t = min(uint(w.z * float(BRDF_HIST_THETA)), BRDF_HIST_THETA - 1u);
  float phi = atan(w.y, w.x);
  if (phi < 0.0) phi += 2.0 * PI;
  uint p = min(uint(phi / (2.0 * PI) * float(BRDF_HIST_PHI)), BRDF_HIST_PHI - 1u);
  return t * BRDF_HIST_PHI + p;
}

// Each of threadsPerProbe threads draws sampleCount / threadsPerProbe samples; the host sums the parts.
// Keep per-thread loops short: llvmpipe ends a shader invocation's loops after 65535 iterations in
// total, silently (LP_MAX_TGSI_LOOP_ITERATIONS, shared by every loop of the invocation).
void moments(uint probeIndex, uint part) {
  BrdfProbeInput probe = ProbeInputs(pc.inputs).v[probeIndex];
  Rng rng = rngCreate(probeIndex * pc.threadsPerProbe + part, 0u, probe.seed);
  vec3 sampled = vec3(0.0), uniform_ = vec3(0.0);
  float pdfSum = 0.0;
  uint lost = 0u, bad = 0u;
  uint count = probe.sampleCount / pc.threadsPerProbe;
  for (uint i = 0u; i < count; ++i) {
    BrdfSample s = probeSample(probe, vec3(rngNext(rng), rngNext2(rng)));
    if (s.pdf == 0.0) lost++;
    if (!isFinite(s.weight) || any(lessThan(s.weight, vec3(0.0)))) bad++; else sampled += s.weight;

    vec3 w = uniformSphere(rngNext2(rng));
    pdfSum += probePdf(probe, w) * 4.0 * PI;
    vec3 f = probeValue(probe, w);
    if (!isFinite(f) || any(lessThan(f, vec3(0.0)))) bad++; else uniform_ += f * 4.0 * PI;
  }
  float n = float(count);
  ProbeOutputs(pc.outputs).v[probeIndex * pc.threadsPerProbe + part] =
      BrdfProbeOutput(sampled / n, pdfSum / n, uniform_ / n, float(lost) / n, bad, 0u, 0u, 0u);
}

void histogram(uint probeIndex, uint part) {
  BrdfProbeInput probe = ProbeInputs(pc.inputs).v[probeIndex];
  BrdfParams m = probeMaterial(probe);
  Rng rng = rngCreate(probeIndex * pc.threadsPerProbe + part, 1u, probe.seed);
  Uints bins = Uints(pc.histogram);
  uint base = probeIndex * BRDF_HIST_THETA * BRDF_HIST_PHI;
  uint count = probe.sampleCount / pc.threadsPerProbe;
  for (uint i = 0u; i < count; ++i) {
    BrdfSample s = sampleBrdf(m, probe.wo, vec3(rngNext(rng), rngNext2(rng)));
    if (s.pdf > 0.0) atomicAdd(bins.v[base + directionBin(s.wi)], 1u);
  }
}

// Midpoint rule on a 16 x 16 grid in (cos theta, phi) inside the bin: d omega = d cos d phi.
void expected(uint probeIndex, uint bin) {
  BrdfProbeInput probe = ProbeInputs(pc.inputs).v[probeIndex];
  BrdfParams m = probeMaterial(probe);
  uint t = bin / BRDF_HIST_PHI, p = bin % BRDF_HIST_PHI;
  float dCos = 1.0 / float(BRDF_HIST_THETA), dPhi = 2.0 * PI / float(BRDF_HIST_PHI);
  const uint N = 16u;
  float sum = 0.0;
  for (uint i = 0u; i < N; ++i) {
    for (uint j = 0u; j < N; ++j) {
      float c = (float(t) + (float(i) + 0.5) / float(N)) * dCos;
      float phi = (float(p) + (float(j) + 0.5) / float(N)) * dPhi;
      float s = sqrt(max(0.0, 1.0 - c * c));
      sum += pdfBrdf(m, probe.wo, vec3(s * cos(phi), s * sin(phi), c));
    }
  }
  Floats(pc.expected).v[probeIndex * BRDF_HIST_THETA * BRDF_HIST_PHI + bin] = sum * dCos * dPhi / float(N * N);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (pc.mode == BRDF_PROBE_MOMENTS) {
    if (i < pc.probeCount * pc.threadsPerProbe) moments(i / pc.threadsPerProbe, i % pc.threadsPerProbe);
  } else if (pc.mode == BRDF_PROBE_HISTOGRAM) {
    if (i < pc.probeCount * pc.threadsPerProbe) histogram(i / pc.threadsPerProbe, i % pc.threadsPerProbe);
  } else {
    uint bins = BRDF_HIST_THETA * BRDF_HIST_PHI;
    if (i < pc.probeCount * bins) expected(i / bins, i % bins);
  }
}
