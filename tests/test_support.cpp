#include "test_support.h"

#include "render/pt/path_tracer.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace manylight::test {

namespace {
// Made in the static's constructor, so that its destructor is registered after (and runs before) the
// exit handler Mesa registers while the device is created, which stops lavapipe's threads: destroying a
// buffer after that crashed (the pipeline library holds one).
struct Shared {
  Shared() {
    ContextOptions options;
    options.validation = true;
    ctx = createContext(options);
    pipelines = std::make_unique<PipelineLibrary>(*ctx);
  }
  ~Shared() {
    pipelines.reset();  // pipelines before the device they belong to
    ctx.reset();
  }
  std::unique_ptr<VulkanContext> ctx;
  std::unique_ptr<PipelineLibrary> pipelines;
};
Shared& shared() {
  static Shared s;
  return s;
}
}  // namespace

VulkanContext& context() { return *shared().ctx; }
PipelineLibrary& pipelines() { return *shared().pipelines; }

void GpuTest::SetUp() { errorsBefore_ = context().validationErrors; }

void GpuTest::TearDown() {
  uint32_t errors = context().validationErrors - errorsBefore_;
  EXPECT_EQ(errors, 0u) << "the validation layer reported errors (printed above)";
}

RenderSettings manyLightSettings(uint32_t lights, Method preset) {
  RenderSettings s = presetSettings(preset);
  s.manyLight.lights.count = lights;
  return s;
}

ManyLightPlan manyLightPlan(const GpuScene& scene, RenderSettings settings, uint32_t width, uint32_t height) {
  settings.frame.width = width;
  settings.frame.height = height;
  GroupsRead read;
  return planManyLight(settings.frame, SettingsView(settings.manyLight, read), scene.features, settings.iteration);
}

RenderOutput renderSettings(GpuScene& scene, RenderSettings settings, uint32_t width, uint32_t height) {
  if (settings.method == Method::PathTracer) {
    settings.frame.width = width;
    settings.frame.height = height;
    return renderPathTraced(context(), pipelines(), scene, planPathTracer(settings.frame, settings.pathTracer, scene.features, settings.iteration));
  }
  return renderManyLight(context(), pipelines(), scene, manyLightPlan(scene, settings, width, height));
}

MethodRun runArgs(GpuScene& scene, const std::string& args, uint32_t width, uint32_t height, PipelineLibrary& library) {
  RenderSettings settings = parseRenderSettings(args);
  settings.frame.width = width;
  settings.frame.height = height;
  return runMethod(settings, context(), library, scene);
}

std::string tempDir(const std::string& name) {
  std::filesystem::path dir = std::filesystem::path(MANYLIGHT_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string scenePath(const std::string& name) { return std::string(MANYLIGHT_SOURCE_DIR) + "/scenes/" + name; }

std::string cornellWithLightNearRedWall(const std::string& tag) {
  std::ifstream in(kCornell);
  nlohmann::json doc = nlohmann::json::parse(in);
  doc["extensionsUsed"].push_back("KHR_lights_punctual");
  doc["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}, {"color", {1.0, 0.95, 0.9}}, {"intensity", 0.6}}};
  doc["nodes"].push_back({{"name", "light near the red wall"}, {"translation", {-0.85, 1.2, 0.1}},
                          {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  doc["scenes"][doc.value("scene", 0)]["nodes"].push_back(doc["nodes"].size() - 1);
  std::string path = tempDir(tag) + "/cornell-light-near-red-wall.gltf";
  std::ofstream(path) << doc.dump();
  return path;
}

void expectCleanRender(const RenderOutput& out) {
  EXPECT_EQ(out.nonFiniteSamples, 0u);
  EXPECT_EQ(out.negativeSamples, 0u);
  EXPECT_TRUE(allFinite(out.image));
}

Image tileMeans(const Image& image, uint32_t block) {
  Image out;
  out.width = image.width / block;
  out.height = image.height / block;
  out.pixels.assign(size_t(out.width) * out.height, glm::vec4(0));
  for (uint32_t y = 0; y < out.height * block; ++y)
    for (uint32_t x = 0; x < out.width * block; ++x)
      out.pixels[(y / block) * out.width + x / block] += image.pixels[y * image.width + x] / float(block * block);
  return out;
}

namespace {
struct SampleMoments {
  double mean = 0, varianceOfMean = 0;
};
SampleMoments momentsOf(const std::vector<Image>& trials, uint32_t pixel, int channel) {
  const double n = double(trials.size());
  double sum = 0, sum2 = 0;
  for (const Image& m : trials) sum += m.pixels[pixel][channel], sum2 += double(m.pixels[pixel][channel]) * m.pixels[pixel][channel];
  const double mean = sum / n;
  return {mean, std::max(0.0, (sum2 - n * mean * mean) / (n - 1)) / n};
}
}  // namespace

WorstT worstTileT(const std::vector<Image>& trials, const Image& expected) {
  WorstT worst;
  for (uint32_t i = 0; i < expected.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const SampleMoments m = momentsOf(trials, i, c);
      const double standardError = std::sqrt(m.varianceOfMean) + 1e-6 * std::abs(m.mean);
      const double difference = std::abs(m.mean - expected.pixels[i][c]);
      const double t = difference > 0 ? difference / standardError : 0.0;  // a black tile matched exactly: 0
      if (t > worst.t || (i == 0 && c == 0)) worst = {t, i, c, m.mean, expected.pixels[i][c]};
    }
  return worst;
}

WorstT worstTileT(const std::vector<Image>& a, const std::vector<Image>& b) {
  WorstT worst;
  for (uint32_t i = 0; i < a.front().pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const SampleMoments ma = momentsOf(a, i, c), mb = momentsOf(b, i, c);
      const double standardError = std::sqrt(ma.varianceOfMean + mb.varianceOfMean) + 1e-6 * std::abs(mb.mean);
      const double difference = std::abs(ma.mean - mb.mean);
      const double t = difference > 0 ? difference / standardError : 0.0;
      if (t > worst.t || (i == 0 && c == 0)) worst = {t, i, c, ma.mean, mb.mean};
    }
  return worst;
}

std::ostream& operator<<(std::ostream& out, const WorstT& w) {
  return out << "t " << w.t << " at tile " << w.tile << " channel " << w.channel << ": " << w.mean << " against " << w.expected;
}

RenderSettings everyLight(RenderSettings s) {
  s.method = Method::Vpl;
  s.manyLight.selection.selection = LightSelection::All;
  return s;
}

std::string usageErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

double imageMean(const Image& image, int channel) {
  double sum = 0;
  for (const auto& p : image.pixels) sum += channel < 0 ? (p.x + p.y + p.z) / 3.0 : p[channel];
  return sum / image.pixels.size();
}

double rmse(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double d = a.pixels[i][c] - b.pixels[i][c];
      sum += d * d;
    }
  return std::sqrt(sum / (3.0 * a.pixels.size()));
}

bool allFinite(const Image& image) {
  for (const auto& p : image.pixels)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
  return true;
}

}  // namespace manylight::test
