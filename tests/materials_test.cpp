// Materials and textures as real files use them, in every method: normal maps tilt the shading normal
// in the glTF tangent frame, and alpha-tested surfaces (MASK, BLEND) let every kind of ray through
// where they are cut out. Scenes are open (a floor, a black panel), so each image has a closed form
// per channel.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/gltf_loader.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

const glm::vec3 kAlbedo(0.8f, 0.5f, 0.2f);  // a different value per channel, so each is checked
const float kIrradiance = 2.0f;
const char* const kMethods[] = {"pt", "vpl", "vsl", "mrcs"};

// The quaternion (x, y, z, w) that turns -z (where glTF lights point) to the unit direction d.
glm::vec4 turnTo(glm::vec3 d) {
  const glm::vec3 from(0, 0, -1);
  const glm::vec3 axis = glm::cross(from, d);
  const float c = glm::dot(from, d);
  if (glm::length(axis) < 1e-6f) return c > 0 ? glm::vec4(0, 0, 0, 1) : glm::vec4(0, 1, 0, 0);
  const float angle = std::acos(c);
  const glm::vec3 a = glm::normalize(axis) * std::sin(angle / 2);
  return {a.x, a.y, a.z, std::cos(angle / 2)};
}

// A floor in the plane y = 0 (normal +y) with texture coordinates (x, z): its tangent is +x and, since
// a glTF image's v runs down, its bitangent cross(N, T) is -z.
void addFloor(GltfBuilder& b, int material, float half = 20) {
  b.addMesh({{-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half}}, {0, 1, 2, 0, 2, 3}, material,
            {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0}}, {{-half, -half}, {-half, half}, {half, half}, {half, -half}});
}

void addSun(GltfBuilder& b, glm::vec3 travelling) {
  b.addLight({{"type", "directional"}, {"intensity", kIrradiance}}, {0, 5, 0}, turnTo(glm::normalize(travelling)));
}

// A 2x2 texture of one RGBA value.
std::vector<uint8_t> uniformTexels(std::vector<uint8_t> rgba) {
  std::vector<uint8_t> out;
  for (int i = 0; i < 4; ++i) out.insert(out.end(), rgba.begin(), rgba.end());
  return out;
}

// A method with `samples` samples per pixel: row-column sampling takes one primary hit per pixel, so it
// averages that many iterations instead.
std::string methodArgs(const std::string& method, int samples) {
  return "--method " + method + (method == "mrcs" ? " --iterations " : " --spp ") + std::to_string(samples);
}

class Materials : public GpuTest {
 protected:
  static Image render(const GltfBuilder& b, const std::string& tag, const std::string& args, uint32_t size) {
    GpuScene scene = uploadScene(context(), loadGltf(b.write(tempDir(tag) + "/scene.gltf")));
    MethodRun run = runArgs(scene, args, size, size);
    destroyGpuScene(context(), scene);
    expectCleanRender(run.output);
    return run.output.image;
  }
  static glm::dvec3 channelMeans(const Image& image) {
    return {imageMean(image, 0), imageMean(image, 1), imageMean(image, 2)};
  }
};

// ---- normal maps ---------------------------------------------------------------------------------

// The normal a texel's bytes encode in the floor's frame (x: +x, y: -z, z: +y), as glTF decodes it.
glm::vec3 floorNormalOf(std::vector<uint8_t> bytes) {
  const glm::vec3 m = glm::vec3(bytes[0], bytes[1], bytes[2]) / 255.0f * 2.0f - 1.0f;
  return glm::normalize(m.x * glm::vec3(1, 0, 0) + m.y * glm::vec3(0, 0, -1) + m.z * glm::vec3(0, 1, 0));
}

// A Lambertian floor seen from above under a sun: each pixel is albedo * E * max(0, n . l) / pi with n
// the mapped normal, so suns from either side of the tilt tell whether the map is read in the tangent
// frame the glTF specification fixes (red along +u, green along -v).
TEST_F(Materials, ANormalMapTiltsTheShadingNormalInTheTangentFrame) {
  struct Case {
    const char* name;
    std::vector<uint8_t> texel;
  };
  const Case maps[] = {{"tilted 45 degrees toward +u", {218, 128, 218, 255}},
                       {"tilted 45 degrees toward -v", {128, 218, 218, 255}}};
  const glm::vec3 suns[] = {{0, -1, 0}, {-1, -1, 0}, {1, -1, 0}, {0, -1, 1}};  // the direction light travels
  for (const Case& map : maps) {
    GltfBuilder b;
    nlohmann::json material = lambertMaterial(kAlbedo);
    material["normalTexture"] = {{"index", b.addTexture(2, 2, uniformTexels(map.texel))}};
    addFloor(b, b.addMaterial(material));
    b.setCamera({0, 1, 0}, 0.5f, kLookDown);
    const glm::vec3 n = floorNormalOf(map.texel);
    for (const glm::vec3 sun : suns) {
      GltfBuilder lit = b;
      addSun(lit, sun);
      const double cosine = std::max(0.0f, glm::dot(n, -glm::normalize(sun)));
      for (const char* method : kMethods) {
        const glm::dvec3 means = channelMeans(render(lit, "normal-map", methodArgs(method, 4), 8));
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(means[c], kAlbedo[c] * kIrradiance * cosine / M_PI, 2e-3 * kAlbedo[c] * kIrradiance)
              << map.name << ", sun along " << sun.x << "," << sun.y << "," << sun.z << ", " << method << ", channel " << c;
      }
    }
  }
}

// A flat map (128, 128, 255) renders as no map, up to its 8-bit encoding: 128 decodes to 1/255, not 0,
// a tilt of 0.3 degrees, which changes a sun at 30 degrees by 0.4 % at most.
TEST_F(Materials, AFlatNormalMapRendersAsNoMap) {
  auto floorScene = [](bool flatMap) {
    GltfBuilder b;
    nlohmann::json material = lambertMaterial(kAlbedo);
    if (flatMap) material["normalTexture"] = {{"index", b.addTexture(2, 2, uniformTexels({128, 128, 255, 255}))}};
    addFloor(b, b.addMaterial(material));
    addSun(b, {-0.5f, -0.866f, 0});
    b.setCamera({0, 1, 0}, 0.5f, kLookDown);
    return b;
  };
  for (const char* method : kMethods) {
    const std::string args = methodArgs(method, 4);
    const glm::dvec3 mapped = channelMeans(render(floorScene(true), "flat-normal-map", args, 8));
    const glm::dvec3 plain = channelMeans(render(floorScene(false), "flat-normal-map", args, 8));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mapped[c] / plain[c], 1.0, 5e-3) << method << ", channel " << c;
  }
}

// ---- alpha ---------------------------------------------------------------------------------------

// A black panel at height 2 over the floor, under a sun straight down, the camera between them looking
// down at 4 x 4 units of floor (the field of view is 2 atan 2): the floor's radiance is the share of the
// sun the panel lets through times albedo * E / pi, per channel. The panel's texture coordinates are
// (x, z), so a 2x2 texture repeats every unit: four periods across the view.
GltfBuilder panelScene(const nlohmann::json& panelMaterial, const std::vector<uint8_t>& panelTexels) {
  GltfBuilder b;
  addFloor(b, b.addMaterial(lambertMaterial(kAlbedo)));
  nlohmann::json material = panelMaterial;
  if (!panelTexels.empty())
    material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", b.addTexture(2, 2, panelTexels)}};
  const float h = 20, y = 2;
  b.addMesh({{-h, y, -h}, {-h, y, h}, {h, y, h}, {h, y, -h}}, {0, 2, 1, 0, 3, 2}, b.addMaterial(material),
            {{0, -1, 0}, {0, -1, 0}, {0, -1, 0}, {0, -1, 0}}, {{-h, -h}, {-h, h}, {h, h}, {h, -h}});
  addSun(b, {0, -1, 0});
  b.setCamera({0, 1, 0}, 2 * std::atan(2.0f), kLookDown);
  return b;
}

nlohmann::json blackPanel(const char* alphaMode, double alpha = 1) {
  nlohmann::json m = lambertMaterial(glm::vec3(0), glm::vec3(0), true);
  m["pbrMetallicRoughness"]["baseColorFactor"] = {0, 0, 0, alpha};
  m["alphaMode"] = alphaMode;
  return m;
}

void expectLetThrough(const glm::dvec3& means, double share, double tolerance, const std::string& what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(means[c] / (kAlbedo[c] * kIrradiance / M_PI), share, tolerance) << what << ", channel " << c;
}

// A fully opaque MASK panel shades as no alpha: the floor under it is black, and so is it under an
// OPAQUE panel whose texture's alpha is 0 (OPAQUE ignores alpha).
TEST_F(Materials, AnOpaqueMaskAndAnOpaqueModeCastAFullShadow) {
  const Image opaqueMask = render(panelScene(blackPanel("MASK"), uniformTexels({255, 255, 255, 255})), "opaque-mask",
                                  "--method pt --spp 4", 16);
  const Image alphaIgnored = render(panelScene(blackPanel("OPAQUE"), uniformTexels({255, 255, 255, 0})), "opaque-mask",
                                    "--method pt --spp 4", 16);
  EXPECT_EQ(imageMean(opaqueMask), 0.0);
  EXPECT_EQ(imageMean(alphaIgnored), 0.0);
}

// A MASK panel of a 2x2 checker of alpha 0 and 1: its bilinear alpha is cut at 0.5, and a shift by one
// texel turns alpha into 1 - alpha, so exactly half of every period is cut out: the floor gets half the
// sun, in every method (the VPL methods' shadow maps and shadow rays, the path tracer's shadow rays).
TEST_F(Materials, AMaskedPanelCastsItsPatternsShadowInEveryMethod) {
  const std::vector<uint8_t> checker = {255, 255, 255, 0, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 0};
  const GltfBuilder scene = panelScene(blackPanel("MASK"), checker);
  for (const char* method : kMethods)
    expectLetThrough(channelMeans(render(scene, "masked-panel", methodArgs(method, 16), 32)),
                     0.5, 0.015, method);
}

// A BLEND panel of alpha 0.3 covers 30 % of its surface, the same points for every ray: the floor gets
// 70 % of the sun.
TEST_F(Materials, ABlendedPanelLetsThroughOneMinusItsAlpha) {
  const GltfBuilder scene = panelScene(blackPanel("BLEND", 0.3), {});
  for (const char* method : kMethods)
    expectLetThrough(channelMeans(render(scene, "blended-panel", methodArgs(method, 16), 32)),
                     0.7, 0.015, method);
}

TEST(MaterialFiles, BadAlphaModesAndCutoffsAreRefusedNamingThem) {
  auto load = [](const nlohmann::json& material) {
    GltfBuilder b;
    addFloor(b, b.addMaterial(material));
    return loadGltf(b.write(tempDir("bad-alpha") + "/scene.gltf"));
  };
  nlohmann::json unknownMode = lambertMaterial(kAlbedo);
  unknownMode["alphaMode"] = "CUTOUT";
  nlohmann::json negativeCutoff = lambertMaterial(kAlbedo);
  negativeCutoff["alphaMode"] = "MASK";
  negativeCutoff["alphaCutoff"] = -0.5;
  for (const auto& [material, where] : {std::pair{unknownMode, "/materials/0/alphaMode"},
                                        std::pair{negativeCutoff, "/materials/0/alphaCutoff"}}) {
    try {
      load(material);
      ADD_FAILURE() << where << " was taken";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace manylight::test
