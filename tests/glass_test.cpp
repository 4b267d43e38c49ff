// Glass (KHR_materials_transmission, _ior, _volume): what a slab and a sheet let through has a closed
// form (Fresnel's reflectance at each interface, the medium's absorption, the interreflections between
// the two faces), and glass that absorbs nothing under a constant environment leaves every pixel at the
// environment's radiance. Checked per channel, in the path tracer and in the many-light methods, whose
// camera paths go through glass as the path tracer's do.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/environment.h"
#include "scene/gltf_loader.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

const glm::vec3 kEmitted(1.0f, 0.6f, 0.3f);  // a different value per channel, so each is checked

// An emitter facing +z at z = -2, seen by a narrow camera at z = 2 through what the test puts between.
GltfBuilder emitterBehind() {
  GltfBuilder b;
  b.addMesh({{-3, -3, -2}, {3, -3, -2}, {3, 3, -2}, {-3, 3, -2}}, {0, 1, 2, 0, 2, 3},
            b.addMaterial(lambertMaterial(glm::vec3(0), kEmitted)));
  b.setCamera({0, 0, 2}, 0.2f);
  return b;
}

class Glass : public GpuTest {
 protected:
  static Image render(const GltfBuilder& b, const std::string& tag, const std::string& args, uint32_t size,
                      const SceneLoadOptions& load = {}) {
    GpuScene scene = uploadScene(context(), loadGltf(b.write(tempDir(tag) + "/scene.gltf"), load));
    MethodRun run = runArgs(scene, args, size, size);
    destroyGpuScene(context(), scene);
    expectCleanRender(run.output);
    return run.output.image;
  }
};

// A camera path crosses each face with probability 1 - R: at 16x16 pixels, 256 paths per pixel keep the
// image's relative noise near 0.1 %.
const char* const kMethods[] = {"--method pt --spp 256", "--method vpl --spp 64", "--method vsl --spp 64", "--method mrcs --spp 64"};

double normalReflectance(double ior) { return std::pow((ior - 1) / (ior + 1), 2); }

// A slab of index 1.5 (R = 0.04 at each face) whose medium lets tau through over its thickness: the
// light crosses both faces and any even number of internal reflections, (1 - R)^2 tau / (1 - R^2 tau^2).
TEST_F(Glass, ASlabTransmitsWhatFresnelAndItsMediumSay) {
  const glm::vec3 tau(0.9f, 0.6f, 0.3f);
  const float thickness = 0.2f;
  GltfBuilder b = emitterBehind();
  b.addBox({-1, -1, -0.5f - thickness}, {1, 1, -0.5f}, b.addMaterial(glassMaterial(glm::vec3(1), 1.5f, true, tau, thickness)));
  const double R = normalReflectance(1.5);
  for (const char* method : kMethods) {
    SCOPED_TRACE(method);
    const Image image = render(b, "glass-slab", method, 16);
    for (int c = 0; c < 3; ++c) {
      const double T = (1 - R) * (1 - R) * tau[c] / (1 - R * R * tau[c] * tau[c]);
      EXPECT_NEAR(imageMean(image, c), kEmitted[c] * T, 5e-3 * kEmitted[c]) << "channel " << c;
    }
  }
}

// Without a volume the surface is a thin sheet: light goes through unbent, 1 - R of it, tinted by the
// base colour.
TEST_F(Glass, AThinSheetPassesOneMinusFresnelTimesItsTint) {
  const glm::vec3 tint(0.9f, 0.6f, 0.3f);
  GltfBuilder b = emitterBehind();
  b.addMesh({{-1, -1, -0.5f}, {1, -1, -0.5f}, {1, 1, -0.5f}, {-1, 1, -0.5f}}, {0, 1, 2, 0, 2, 3},
            b.addMaterial(glassMaterial(tint, 1.5f, false)));
  const double R = normalReflectance(1.5);
  for (const char* method : kMethods) {
    SCOPED_TRACE(method);
    const Image image = render(b, "glass-sheet", method, 16);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(imageMean(image, c), kEmitted[c] * (1 - R) * tint[c], 5e-3 * kEmitted[c]) << "channel " << c;
  }
}

// Glass that absorbs nothing loses nothing: a smooth ball of index 1.5 under a constant environment L
// (light refracted in, reflected inside, refracted out, and every path's sum) is L in every pixel.
TEST_F(Glass, AClearBallUnderAConstantEnvironmentIsTheEnvironment) {
  GltfBuilder b;
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  icosphere(3, 1, false, positions, indices);
  b.addMesh(positions, indices, b.addMaterial(glassMaterial(glm::vec3(1), 1.5f, true)), positions);  // radial normals
  b.setCamera({0, 0, 3}, 0.8f);
  SceneLoadOptions load;
  load.environment.color = glm::vec3(1.0f, 2.0f, 0.5f);
  for (const char* method : {"--method pt --spp 256", "--method vpl --spp 64"}) {
    SCOPED_TRACE(method);
    const Image image = render(b, "glass-furnace", method, 16, load);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(imageMean(image, c), (*load.environment.color)[c], 0.015 * (*load.environment.color)[c]) << "channel " << c;
  }
}

TEST(GlassFiles, TheExtensionsAreReadIntoTheMaterial) {
  GltfBuilder b;
  b.addMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2}, b.addMaterial(glassMaterial({1, 1, 1}, 1.33f, true, {0.5f, 1, 1}, 2)));
  b.addMesh({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {0, 1, 2}, b.addMaterial(glassMaterial({1, 1, 1}, 1.5f, false)));
  const Scene scene = loadGltf(b.write(tempDir("glass-files") + "/scene.gltf"));
  const gpu::Material& ball = scene.materials[0];
  EXPECT_EQ(ball.transmission, 1.0f);
  EXPECT_FLOAT_EQ(ball.ior, 1.33f);
  EXPECT_EQ(ball.flags & gpu::MATERIAL_THIN_WALLED, 0u);
  EXPECT_FLOAT_EQ(ball.attenuation.x, -std::log(0.5f) / 2);
  EXPECT_EQ(ball.attenuation.y, 0.0f);
  EXPECT_NE(scene.materials[1].flags & gpu::MATERIAL_THIN_WALLED, 0u);
  for (const std::string& w : scene.warnings) EXPECT_EQ(w.find("KHR_materials_transmission"), std::string::npos) << w;
}

TEST(GlassFiles, OutOfRangeValuesAreRefusedNamingThem) {
  struct Case {
    const char* extension;
    nlohmann::json value;
    const char* named;
  };
  const Case cases[] = {
      {"KHR_materials_ior", {{"ior", 0.5}}, "/materials/0/extensions/KHR_materials_ior/ior"},
      {"KHR_materials_transmission", {{"transmissionFactor", 1.5}}, "/materials/0/extensions/KHR_materials_transmission/transmissionFactor"},
      {"KHR_materials_volume", {{"attenuationDistance", 0.0}}, "/materials/0/extensions/KHR_materials_volume/attenuationDistance"},
      {"KHR_materials_volume", {{"attenuationColor", {1, 2, 1}}}, "/materials/0/extensions/KHR_materials_volume/attenuationColor/1"},
  };
  for (const Case& c : cases) {
    GltfBuilder b;
    nlohmann::json material = lambertMaterial(glm::vec3(1));
    material["extensions"][c.extension] = c.value;
    b.addMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2}, b.addMaterial(material));
    try {
      loadGltf(b.write(tempDir("glass-refused") + "/scene.gltf"));
      ADD_FAILURE() << c.named << " was taken";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(c.named), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace manylight::test
