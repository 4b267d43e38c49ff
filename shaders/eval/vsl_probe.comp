#version 460
#extension GL_GOOGLE_include_directive : require
// Numerical checks of the virtual spherical light's cone integral (vsl.glsl), run by the tests: the
// renderer's estimator, many times over for its mean and variance, against brute-force integration of the
// same integrand by the midpoint rule on a fine grid in (theta, phi) over the cone.
#include "many_light/vsl.glsl"
#include "eval/eval_types.h"
layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { VslProbePush pc; };
layout(buffer_reference, scalar) readonly buffer ProbeInputs { VslProbeInput v[]; };
layout(buffer_reference, scalar) buffer ProbeOutputs { VslProbeOutput v[]; };
layout(buffer_reference, scalar) buffer QuadratureRows { vec4 v[]; };

VslEnd probeEnd(VslProbeEnd e) {
  Surface s;
  s.position = e.position;
  s.geometricNormal = e.normal;
  s.normal = e.normal;
  s.tangent = e.tangent;
  s.bitangent = cross(e.normal, e.tangent);
  s.emission = vec3(0.0);
  s.lightIndex = NO_LIGHT;
  s.brdf = BrdfParams(e.baseColor, e.metallic, e.alpha, e.specular, vec3(1.0));
  return VslEnd(s, toLocal(s, e.fixedDirection), e.diffuseOnly != 0u);
}

// Each thread: estimatesPerThread estimates, each with its own seed, as the renderer makes one per pair.
// Keep per-thread loops short: llvmpipe ends an invocation's loops after 65535 iterations in total.
void estimate(uint probeIndex, uint part) {
  VslProbeInput probe = ProbeInputs(pc.inputs).v[probeIndex];
  VslEnd x = probeEnd(probe.receiver), p = probeEnd(probe.light);
  VslProbeOutput out_ = VslProbeOutput(vec3(0.0), 0u, vec3(0.0), 0u);
  for (uint i = 0u; i < probe.estimatesPerThread; ++i) {
    uint seed = pcgHash(probe.seed ^ pcgHash(part * probe.estimatesPerThread + i));
    VslIntegral integral = vslIntegral(x, p, probe.radius, probe.samplesPerStrategy, seed);
    out_.nonFinite += integral.nonFinite;
    vec3 e = integral.emitted;
    if (!isFinite(e)) {
      out_.nonFinite++;
      continue;
    }
    if (any(lessThan(e, vec3(0.0)))) out_.negative++;
    out_.sum += e;
    out_.sumSquares += e * e;
  }
  ProbeOutputs(pc.outputs).v[probeIndex * pc.threadsPerProbe + part] = out_;
}

// Row `row` of an N x N midpoint grid in (theta, phi) over the cone (x inside the sphere: the hemisphere
// above x), d omega = sin(theta) d theta d phi.
void quadratureRow(uint probeIndex, uint row) {
  VslProbeInput probe = ProbeInputs(pc.inputs).v[probeIndex];
  VslEnd x = probeEnd(probe.receiver), p = probeEnd(probe.light);
  vec3 d = p.surface.position - x.surface.position;
  float dist = length(d);
  VslCone cone = vslCone(dist > 0.0 ? d / dist : x.surface.normal, dist, x.surface.normal, probe.radius);
  float thetaMax = cone.inside ? 0.5 * PI : acos(1.0 - cone.oneMinusCos);
  if (!cone.inside && cone.oneMinusCos < 1e-4) thetaMax = sqrt(cone.oneMinusCos * (2.0 - cone.oneMinusCos));
  uint n = pc.quadratureSize;
  float dTheta = thetaMax / float(n), dPhi = 2.0 * PI / float(n);
  float theta = (float(row) + 0.5) * dTheta;
  vec3 a, b;
  basisFromNormal(cone.axis, a, b);
  vec3 sum = vec3(0.0);
  for (uint j = 0u; j < n; ++j) {
    float phi = (float(j) + 0.5) * dPhi;
    vec3 w = sin(theta) * cos(phi) * a + sin(theta) * sin(phi) * b + cos(theta) * cone.axis;
    sum += vslIntegrand(x, p, w).emitted;
  }
  float norm = sin(theta) * dTheta * dPhi / (PI * probe.radius * probe.radius);
  QuadratureRows(pc.quadrature).v[probeIndex * n + row] = vec4(sum * norm, 0.0);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (pc.mode == VSL_PROBE_ESTIMATE) {
    if (i < pc.probeCount * pc.threadsPerProbe) estimate(i / pc.threadsPerProbe, i % pc.threadsPerProbe);
  } else if (i < pc.probeCount * pc.quadratureSize) {
    quadratureRow(i / pc.quadratureSize, i % pc.quadratureSize);
  }
}
