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

// A floor in the plane y = 0 (normal +y) with texture coordinates (x, z): its tangent is +x and, since
// a glTF image's v runs down, its bitangent cross(N, T) is -z.
void addFloor(GltfBuilder& b, int material, float half = 20) {
  b.addMesh({{-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half}}, {0, 1, 2, 0, 2, 3}, material,
            {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0}}, {{-half, -half}, {-half, half}, {half, half}, {half, -half}});
}

void addSun(GltfBuilder& b, glm::vec3 travelling) {
  b.addLight({{"type", "directional"}, {"intensity", kIrradiance}}, {0, 5, 0}, turnMinusZTo(glm::normalize(travelling)));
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

// ---- texture coordinates, samplers, vertex colours -------------------------------------------------

// A floor seen from above across 4 x 4 units, its texture coordinate u running 0..2 from the left edge
// of the image to the right (u = (x + 2) / 2), textured with a 2x1 image: black, then white. Each quarter
// of the image spans half a texture width, so each quarter's mean says what the sampler did.
struct TexturedFloor {
  GltfBuilder builder;
  int texture = -1;
  nlohmann::json material;
};

TexturedFloor texturedFloor() {
  TexturedFloor f;
  f.texture = f.builder.addTexture(2, 1, {0, 0, 0, 255, 255, 255, 255, 255});
  f.material = lambertMaterial(kAlbedo);
  f.material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", f.texture}};
  return f;
}

void finishFloor(TexturedFloor& f, const std::vector<glm::vec2>& uv0) {
  const float h = 20;
  f.builder.addMesh({{-h, 0, -h}, {-h, 0, h}, {h, 0, h}, {h, 0, -h}}, {0, 1, 2, 0, 2, 3}, f.builder.addMaterial(f.material),
                    {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0}}, uv0);
  addSun(f.builder, {0, -1, 0});
  f.builder.setCamera({0, 1, 0}, 2 * std::atan(2.0f), kLookDown);
}

// u = (x + 2) / 2 and v = (z + 2) / 2 at the floor's corners (x, z = -20 or 20).
const std::vector<glm::vec2> kFloorUv = {{-9, -9}, {-9, 11}, {11, 11}, {11, -9}};

// The share of white in each quarter of the image, left to right, per channel.
std::vector<glm::dvec3> quarterShares(const Image& image) {
  std::vector<glm::dvec3> shares(4, glm::dvec3(0));
  for (uint32_t y = 0; y < image.height; ++y)
    for (uint32_t x = 0; x < image.width; ++x)
      shares[x * 4 / image.width] += glm::dvec3(image.pixels[y * image.width + x]);
  const double perQuarter = image.width * image.height / 4.0;
  for (glm::dvec3& s : shares) s /= perQuarter * glm::dvec3(kAlbedo) * double(kIrradiance / M_PI);
  return shares;
}

void expectQuarters(const Image& image, std::vector<double> expected, double tolerance, const std::string& what) {
  const std::vector<glm::dvec3> shares = quarterShares(image);
  for (int q = 0; q < 4; ++q)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(shares[q][c], expected[q], tolerance) << what << ", quarter " << q << ", channel " << c;
}

// Wrap modes and the magnification filter, as the texture's sampler asks: repeat and mirrored repeat
// and clamp to edge differ in the right half (u 1..2), nearest and linear in every quarter (bilinear
// between texel centres at u = 0.25 and 0.75 averages 1/4 and 3/4 over them).
TEST_F(Materials, SamplersWrapAndFilterAsTheyAsk) {
  struct Case {
    int wrapS, magFilter;
    std::vector<double> quarters;
  };
  const Case cases[] = {{10497, 9728, {0, 1, 0, 1}}, {33648, 9728, {0, 1, 1, 0}}, {33071, 9728, {0, 1, 1, 1}},
                        {10497, 9729, {0.25, 0.75, 0.25, 0.75}}};
  for (const Case& c : cases) {
    TexturedFloor f = texturedFloor();
    finishFloor(f, kFloorUv);
    nlohmann::json doc = f.builder.document();
    doc["samplers"] = {{{"wrapS", c.wrapS}, {"wrapT", 10497}, {"magFilter", c.magFilter}}};
    doc["textures"][f.texture]["sampler"] = 0;
    const std::string path = GltfBuilder::write(doc, tempDir("samplers") + "/scene.gltf");
    GpuScene scene = uploadScene(context(), loadGltf(path));
    MethodRun run = runArgs(scene, "--method pt --spp 16", 16, 16);
    destroyGpuScene(context(), scene);
    expectQuarters(run.output.image, c.quarters, 0.02, "wrapS " + std::to_string(c.wrapS) + ", magFilter " + std::to_string(c.magFilter));
  }
}

// A texture reading TEXCOORD_1 through KHR_texture_transform samples what the transformed coordinates
// give: set 1 holds (v, u / 2), which scale (1, 2) and a rotation by 90 degrees turn back into (u, -v),
// and an offset of 0.5 in u shifts the stripes by a quarter. Set 0 is constant (black everywhere), so a
// texture that read it, or ignored the transform, would not give the stripes.
TEST_F(Materials, TheSecondTexCoordSetThroughATextureTransformSamplesTheTransformedCoordinates) {
  for (const double offset : {0.0, 0.5}) {
    TexturedFloor f = texturedFloor();
    f.material["pbrMetallicRoughness"]["baseColorTexture"] = {
        {"index", f.texture},
        {"texCoord", 1},
        {"extensions", {{"KHR_texture_transform", {{"rotation", M_PI / 2}, {"scale", {1, 2}}, {"offset", {offset, 0}}}}}}};
    finishFloor(f, std::vector<glm::vec2>(4, glm::vec2(0.25f, 0.5f)));
    std::vector<float> uv1;
    for (glm::vec2 uv : kFloorUv) uv1.insert(uv1.end(), {uv.y, uv.x / 2});
    f.builder.addAttribute("TEXCOORD_1", uv1, 2);
    nlohmann::json doc = f.builder.document();
    doc["samplers"] = {{{"magFilter", 9728}}};
    doc["textures"][f.texture]["sampler"] = 0;
    GpuScene scene = uploadScene(context(), loadGltf(GltfBuilder::write(doc, tempDir("texcoord1") + "/scene.gltf")));
    MethodRun run = runArgs(scene, "--method pt --spp 16", 16, 16);
    destroyGpuScene(context(), scene);
    expectQuarters(run.output.image, offset == 0 ? std::vector<double>{0, 1, 0, 1} : std::vector<double>{1, 0, 1, 0}, 0.02,
                   "offset " + std::to_string(offset));
  }
}

// COLOR_0 multiplies the base colour, per channel, in every method.
TEST_F(Materials, VertexColoursMultiplyTheBaseColour) {
  const glm::vec3 color(0.5f, 1.0f, 0.25f);
  GltfBuilder b;
  addFloor(b, b.addMaterial(lambertMaterial(kAlbedo)));
  std::vector<float> colors;
  for (int i = 0; i < 4; ++i) colors.insert(colors.end(), {color.x, color.y, color.z});
  b.addAttribute("COLOR_0", colors, 3);
  addSun(b, {0, -1, 0});
  b.setCamera({0, 1, 0}, 0.5f, kLookDown);
  for (const char* method : kMethods) {
    const glm::dvec3 means = channelMeans(render(b, "vertex-colours", methodArgs(method, 4), 8));
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(means[c], kAlbedo[c] * color[c] * kIrradiance / M_PI, 1e-3 * kIrradiance) << method << ", channel " << c;
  }
}

// What the renderer ignores is named in one warning, each with the first element that uses it; what it
// takes (KHR_texture_transform, TEXCOORD_1, COLOR_0) is not in it.
TEST(MaterialFiles, WhatIsIgnoredIsNamedInOneWarning) {
  GltfBuilder b;
  addFloor(b, b.addMaterial(lambertMaterial(kAlbedo)));
  b.addAttribute("TEXCOORD_2", std::vector<float>(8, 0.0f), 2);
  b.addAttribute("COLOR_0", std::vector<float>(12, 1.0f), 3);
  b.addAttribute("WEIGHTS_0", std::vector<float>(16, 0.25f), 4);
  nlohmann::json doc = b.document();
  doc["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_texture_transform"};
  const Scene scene = loadGltf(GltfBuilder::write(doc, tempDir("ignored") + "/scene.gltf"));
  std::vector<std::string> ignored;
  for (const std::string& w : scene.warnings)
    if (w.rfind("not supported, ignored:", 0) == 0) ignored.push_back(w);
  ASSERT_EQ(ignored.size(), 1u);
  for (const char* named : {"extension KHR_materials_clearcoat (/extensionsUsed/0)",
                            "texture coordinate sets above 1 (/meshes/0/primitives/0/attributes/TEXCOORD_2)",
                            "skinning (the rest pose is rendered) (/meshes/0/primitives/0/attributes/WEIGHTS_0)"})
    EXPECT_NE(ignored[0].find(named), std::string::npos) << ignored[0];
  for (const char* taken : {"KHR_texture_transform", "COLOR_0"}) EXPECT_EQ(ignored[0].find(taken), std::string::npos) << ignored[0];
}

// The vertex colour's alpha multiplies the material's: a BLEND panel of factor alpha 1 and COLOR_0 alpha
// 0.3 lets 70 % of the sun through, as the panel of factor alpha 0.3 does.
TEST_F(Materials, AVertexColoursAlphaCoversABlendedPanel) {
  GltfBuilder scene = panelScene(blackPanel("BLEND", 1.0), {});
  std::vector<float> colors;
  for (int i = 0; i < 4; ++i) colors.insert(colors.end(), {1, 1, 1, 0.3f});
  scene.addAttribute("COLOR_0", colors, 4);  // the panel: the last mesh panelScene adds
  for (const char* method : {"pt", "vpl"})
    expectLetThrough(channelMeans(render(scene, "vertex-alpha-panel", methodArgs(method, 16), 32)), 0.7, 0.015, method);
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
