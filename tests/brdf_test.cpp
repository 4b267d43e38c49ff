// The GLSL BRDF (shaders/lib/brdf.glsl) and glass (glass.glsl), exercised on the device through
// brdf_probe.comp: energy, pdf normalisation, sampling weights, and a chi-square test of the BRDF's
// sampled directions against its pdf.
#include <cmath>

#include "gpu/buffers.h"
#include "shaders/eval/eval_types.h"
#include "gpu/pass_runner.h"
#include "test_support.h"

namespace manylight::test {
namespace {

constexpr uint32_t kBins = gpu::BRDF_HIST_THETA * gpu::BRDF_HIST_PHI;

struct ProbeRun {
  std::vector<gpu::BrdfProbeOutput> outputs;
  std::vector<uint32_t> histogram;
  std::vector<float> expected;
};

gpu::BrdfProbeInput probe(float roughness, float metallic, float specular, float anisotropy, float thetaDegrees,
                          uint32_t samples) {
  float theta = thetaDegrees * float(M_PI) / 180;
  // wo off the anisotropy axis so that anisotropic lobes are asymmetric in phi.
  glm::vec3 wo(std::sin(theta) * std::cos(0.6f), std::sin(theta) * std::sin(0.6f), std::cos(theta));
  return {wo, roughness, glm::vec3(1.0f), metallic, specular, anisotropy, samples, 17};
}

ProbeRun runProbes(const std::vector<gpu::BrdfProbeInput>& inputs, bool withHistogram) {
  VulkanContext& ctx = context();
  const Pipeline& pipeline = pipelines().get("brdf_probe");
  uint32_t n = uint32_t(inputs.size());
  Buffer in = createBufferWith<gpu::BrdfProbeInput>(ctx, inputs, "probe inputs");
  const uint32_t threadsPerProbe = 64;
  Buffer out = createBuffer(ctx, sizeof(gpu::BrdfProbeOutput) * n * threadsPerProbe, "probe outputs");
  Buffer hist = createBuffer(ctx, sizeof(uint32_t) * kBins * n, "probe histogram");
  Buffer expected = createBuffer(ctx, sizeof(float) * kBins * n, "probe expected");
  clearBuffer(ctx, hist);
  PassRunner runner(ctx);
  auto run = [&](uint32_t mode, uint32_t threads) {
    runner.run("brdf_probe", [&](VkCommandBuffer cmd) {
      gpu::BrdfProbePush push{in.address, out.address, hist.address, expected.address, n, mode, threadsPerProbe, 0};
      dispatch(cmd, pipeline, threads, push);
    });
  };
  run(gpu::BRDF_PROBE_MOMENTS, n * threadsPerProbe);
  if (withHistogram) {
    run(gpu::BRDF_PROBE_HISTOGRAM, n * threadsPerProbe);
    run(gpu::BRDF_PROBE_EXPECTED, n * kBins);
  }
  ProbeRun result;
  auto parts = downloadAll<gpu::BrdfProbeOutput>(ctx, out, size_t(n) * threadsPerProbe);
  for (uint32_t p = 0; p < n; ++p) {  // equal-sized parts: their mean is the probe's mean
    gpu::BrdfProbeOutput sum{};
    for (uint32_t t = 0; t < threadsPerProbe; ++t) {
      const auto& part = parts[p * threadsPerProbe + t];
      sum.albedoSampled += part.albedoSampled / float(threadsPerProbe);
      sum.pdfIntegral += part.pdfIntegral / float(threadsPerProbe);
      sum.albedoUniform += part.albedoUniform / float(threadsPerProbe);
      sum.lostFraction += part.lostFraction / float(threadsPerProbe);
      sum.nonFinite += part.nonFinite;
    }
    result.outputs.push_back(sum);
  }
  if (withHistogram) {
    result.histogram = downloadAll<uint32_t>(ctx, hist, size_t(kBins) * n);
    result.expected = downloadAll<float>(ctx, expected, size_t(kBins) * n);
  }
  return result;
}

std::string describe(const gpu::BrdfProbeInput& p) {
  return "roughness " + std::to_string(p.roughness) + " metallic " + std::to_string(p.metallic) + " specular " +
         std::to_string(p.specularFactor) + " anisotropy " + std::to_string(p.anisotropyStrength) + " cos(theta_o) " +
         std::to_string(p.wo.z);
}

class Brdf : public GpuTest {};

TEST_F(Brdf, EnergyIsConservedAndSamplingWeightsMatchTheIntegral) {
  std::vector<gpu::BrdfProbeInput> inputs;
  for (float roughness : {0.0f, 0.05f, 0.2f, 0.5f, 1.0f})
    for (float metallic : {0.0f, 1.0f})
      for (float specular : {0.0f, 1.0f})
        for (float anisotropy : {0.0f, 0.8f})
          for (float theta : {0.0f, 45.0f, 80.0f, 89.5f})
            inputs.push_back(probe(roughness, metallic, specular, anisotropy, theta, 1u << 18));
  ProbeRun run = runProbes(inputs, false);
  for (size_t i = 0; i < inputs.size(); ++i) {
    const auto& in = inputs[i];
    const auto& out = run.outputs[i];
    SCOPED_TRACE(describe(in));
    EXPECT_EQ(out.nonFinite, 0u);
    // White base colour: the hardest case for energy conservation. Monte Carlo noise is < 0.5% here.
    for (int c = 0; c < 3; ++c) EXPECT_LE(out.albedoSampled[c], 1.01f);
    // Uniform sampling cannot integrate a narrow lobe (alpha = 0.05^2 covers ~1e-5 of the sphere; at
    // alpha = 0.04 and grazing angles its error is still ~5%), so the cross-checks skip those.
    bool uniformReliable = in.roughness >= 0.5f || (in.roughness >= 0.2f && in.wo.z >= 0.5f);
    if (!uniformReliable) continue;
    for (int c = 0; c < 3; ++c) {
      EXPECT_LE(out.albedoUniform[c], 1.02f);
      EXPECT_NEAR(out.albedoSampled[c], out.albedoUniform[c], 0.02f + 0.03f * out.albedoUniform[c])
          << "f cos / pdf does not average to the integral of f cos: pdf and sampler disagree";
    }
    {
      EXPECT_NEAR(out.pdfIntegral, 1.0f - out.lostFraction, 0.03f) << "the pdf does not integrate to the sampled mass";
    }
  }
}

// Glass (shaders/lib/glass.glsl) as light paths sample it (importance): entering an index of 1.5, leaving
// it (past the critical angle at 45 and 80 degrees, where all of it is reflected) and a thin sheet. A
// smooth interface splits every ray between reflection and transmission, F + (1 - F) = 1; a rough one
// loses what single scattering leaves out, never gains; and where uniform sampling can integrate the lobe,
// the sampler's weights average to the integral of f |cos| over the whole sphere, so sampler, pdf and
// BSDF agree (what MIS with light samples relies on).
TEST_F(Brdf, GlassConservesEnergyAndItsSamplingWeightsMatchTheIntegral) {
  struct Kind {
    uint32_t kind;
    float eta;
    const char* name;
  };
  const Kind kinds[] = {{gpu::BRDF_PROBE_GLASS, 1.5f, "entering glass"},
                        {gpu::BRDF_PROBE_GLASS, 1 / 1.5f, "leaving glass"},
                        {gpu::BRDF_PROBE_THIN_GLASS, 1.5f, "thin sheet"}};
  std::vector<gpu::BrdfProbeInput> inputs;
  std::vector<const char*> names;
  for (const Kind& kind : kinds)
    for (float roughness : {0.0f, 0.3f, 0.6f, 1.0f})
      for (float theta : {0.0f, 45.0f, 80.0f}) {
        gpu::BrdfProbeInput in = probe(roughness, 0, 1, 0, theta, 1u << 18);
        in.kind = kind.kind;
        in.eta = kind.eta;
        inputs.push_back(in);
        names.push_back(kind.name);
      }
  ProbeRun run = runProbes(inputs, false);
  for (size_t i = 0; i < inputs.size(); ++i) {
    const auto& in = inputs[i];
    const auto& out = run.outputs[i];
    SCOPED_TRACE(std::string(names[i]) + ", " + describe(in));
    EXPECT_EQ(out.nonFinite, 0u);
    for (int c = 0; c < 3; ++c) {
      EXPECT_LE(out.albedoSampled[c], 1.01f);
      if (in.roughness == 0) EXPECT_NEAR(out.albedoSampled[c], 1.0f, 0.01f) << "a smooth interface loses or gains light";
    }
    // Uniform sampling integrates only wide lobes: refraction into the denser side narrows the lobe, and
    // at roughness 0.3 some 300 of the 2^18 uniform directions fall inside it (~6 % noise).
    if (in.roughness < 0.6f) continue;
    EXPECT_NEAR(out.pdfIntegral, 1.0f - out.lostFraction, 0.03f) << "the pdf does not integrate to the sampled mass";
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(out.albedoSampled[c], out.albedoUniform[c], 0.02f + 0.03f * out.albedoUniform[c])
          << "f |cos| / pdf does not average to the integral of f |cos|: pdf and sampler disagree";
  }
}

// Inverse of the standard normal's upper tail, by bisection on erfc (accurate far beyond what we need).
double normalQuantile(double upperTail) {
  double lo = 0, hi = 10;
  for (int i = 0; i < 100; ++i) {
    double mid = (lo + hi) / 2;
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > upperTail ? lo : hi) = mid;
  }
  return lo;
}

// Wilson–Hilferty approximation of the chi-square quantile with k degrees of freedom.
double chiSquareCritical(double k, double upperTail) {
  double z = normalQuantile(upperTail);
  double a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

TEST_F(Brdf, SampledDirectionsFollowThePdf) {
  std::vector<gpu::BrdfProbeInput> inputs;
  const uint32_t samples = 1u << 20;
  for (float roughness : {0.3f, 0.6f, 1.0f})
    for (float metallic : {0.0f, 1.0f})
      for (float anisotropy : {0.0f, 0.7f})
        for (float theta : {30.0f, 70.0f}) inputs.push_back(probe(roughness, metallic, 1.0f, anisotropy, theta, samples));
  ProbeRun run = runProbes(inputs, true);
  // Family-wise significance 1e-3 over all probes (Šidák).
  const double perProbe = 1 - std::pow(1 - 1e-3, 1.0 / inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i) {
    SCOPED_TRACE(describe(inputs[i]));
    double chi2 = 0, pooledObserved = 0, pooledExpected = 0;
    int dof = -1;
    for (uint32_t b = 0; b < kBins; ++b) {
      double observed = run.histogram[i * kBins + b];
      double expected = double(run.expected[i * kBins + b]) * samples;
      if (expected < 5) {  // merge sparse bins so the chi-square approximation holds
        pooledObserved += observed;
        pooledExpected += expected;
        continue;
      }
      chi2 += (observed - expected) * (observed - expected) / expected;
      dof++;
    }
    if (pooledExpected >= 5) {
      chi2 += (pooledObserved - pooledExpected) * (pooledObserved - pooledExpected) / pooledExpected;
      dof++;
    } else {
      EXPECT_LT(pooledObserved, 30) << "samples where the pdf says there should be almost none";
    }
    ASSERT_GT(dof, 10);
    EXPECT_LT(chi2, chiSquareCritical(dof, perProbe)) << "dof " << dof;
  }
}

}  // namespace
}  // namespace manylight::test
