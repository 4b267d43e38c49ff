// The environment light: its sampling tables on the host, then on the device the furnace (a convex
// diffuse object under a constant environment is its albedo times the environment, every channel and
// every method; the white furnace, where it is every pixel), a floor's irradiance from an
// importance-sampled map against the map's own integral, Mitsuba's equirectangular convention and the
// rotation, .hdr files, bad files, and the plan and reference counting it as a light.
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <cmath>

#include "eval/reference.h"
#include "render/image_compare.h"
#include "scene/environment.h"
#include "scene/gltf_loader.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

double luminance(glm::vec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

TEST(EnvironmentTables, TexelsAreDrawnByLuminanceTimesSinThetaAndTheIntegralIsTheSpheres) {
  const uint32_t width = 4, height = 8;
  std::vector<glm::vec3> radiance;
  for (uint32_t i = 0; i < width * height; ++i) radiance.push_back(glm::vec3(1 + i % 3, 2, 0.5f * (i % 5)));
  const Environment env = makeEnvironment("test", width, height, radiance, 2, 0);
  double total = 0, weightSum = 0;
  for (uint32_t i = 0; i < width * height; ++i) {
    total += env.texels[i].w;
    weightSum += luminance(2.0f * radiance[i]) * std::sin(M_PI * (i / width + 0.5) / height);
  }
  EXPECT_NEAR(total, 1.0, 1e-6);
  for (uint32_t i = 0; i < width * height; ++i) {
    const double expected = luminance(2.0f * radiance[i]) * std::sin(M_PI * (i / width + 0.5) / height) / weightSum;
    EXPECT_NEAR(env.texels[i].w, expected, 1e-6) << i;
    EXPECT_EQ(glm::vec3(env.texels[i]), 2.0f * radiance[i]) << i;  // the strength applied
  }
  EXPECT_EQ(env.rowCdf.back(), 1.0f);
  for (uint32_t y = 0; y < height; ++y) EXPECT_EQ(env.columnCdf[y * width + width - 1], 1.0f);
  // A constant environment of luminance 1 integrates to the sphere's 4 pi (midpoint rule in theta).
  EnvironmentOptions white;
  white.color = glm::vec3(1);
  EXPECT_NEAR(loadEnvironment(white).luminanceIntegral, 4 * M_PI, 4 * M_PI * 2e-3);
}

TEST(EnvironmentTables, BadFilesAndValuesAreRefusedNamingThem) {
  const std::string dir = tempDir("environment-bad");
  EnvironmentOptions missing;
  missing.file = dir + "/missing.exr";
  try {
    loadEnvironment(missing);
    FAIL() << "a missing file was taken";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.exr"), std::string::npos) << e.what();
  }
  EnvironmentOptions png;
  png.file = dir + "/sky.png";
  const std::vector<uint8_t> pixel = {255, 255, 255};
  stbi_write_png(png.file->c_str(), 1, 1, 3, pixel.data(), 3);
  EXPECT_THROW(loadEnvironment(png), SceneError);
  EnvironmentOptions negative;
  negative.file = dir + "/negative.exr";
  Image image = blackImage(2, 1);
  image.pixels[1] = glm::vec4(1, -1, 1, 1);
  writeExr(*negative.file, image, {});
  try {
    loadEnvironment(negative);
    FAIL() << "a negative texel was taken";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("texel (1, 0)"), std::string::npos) << e.what();
  }
}

// The map direction of texel (x, y)'s centre, by Mitsuba's convention written out here on its own.
glm::vec3 texelCentreDirection(uint32_t x, uint32_t y, uint32_t width, uint32_t height) {
  const double phi = 2 * M_PI * (x + 0.5) / width, theta = M_PI * (y + 0.5) / height;
  return glm::vec3(std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi));
}


class EnvironmentLight : public GpuTest {
 protected:
  static Image render(const std::string& path, const EnvironmentOptions& environment, const std::string& args,
                      uint32_t width, uint32_t height) {
    SceneLoadOptions load;
    load.environment = environment;
    GpuScene scene = uploadScene(context(), loadGltf(path, load));
    MethodRun run = runArgs(scene, args, width, height);
    destroyGpuScene(context(), scene);
    expectCleanRender(run.output);
    return run.output.image;
  }
  static EnvironmentOptions constant(glm::vec3 color) {
    EnvironmentOptions o;
    o.color = color;
    return o;
  }
};

// Every method, at settings whose direct light is as converged as the path tracer's (the many-light
// methods draw the environment by NEE alone, so they take many light samples per primary hit).
const std::vector<std::string> kEveryMethod = {"--method pt --spp 256", "--method vpl --direct-samples 4096",
                                               "--method vsl --direct-samples 4096", "--method mrcs --direct-samples 4096"};

// A convex diffuse object under a constant environment L sees L over its whole hemisphere: every point
// of it is albedo x L, in every channel and every method (no virtual light on it can light another of
// its points); the pixels around it see L itself.
TEST_F(EnvironmentLight, AConvexDiffuseObjectUnderAConstantEnvironmentIsItsAlbedoTimesIt) {
  GltfBuilder b;
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  icosphere(2, 1, false, positions, indices);
  const glm::vec3 albedo(0.8f, 0.5f, 0.2f), L(1.0f, 2.0f, 0.5f);
  b.addMesh(positions, indices, b.addMaterial(lambertMaterial(albedo)));
  b.setCamera({0, 0, 4}, 0.6f);
  const std::string path = b.write(tempDir("environment-furnace") + "/sphere.gltf");
  EnvironmentOptions environment = constant(L / 2.0f);
  environment.strength = 2;
  const uint32_t size = 32;
  for (const std::string& method : kEveryMethod) {
    SCOPED_TRACE(method);
    const Image image = render(path, environment, method, size, size);
    // The middle 6x6 pixels lie on the sphere, the corners off it.
    glm::dvec3 onSphere(0);
    for (uint32_t y = 13; y < 19; ++y)
      for (uint32_t x = 13; x < 19; ++x) onSphere += glm::dvec3(image.pixels[y * size + x]) / 36.0;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(onSphere[c], albedo[c] * L[c], 0.01 * albedo[c] * L[c]) << "channel " << c;
      EXPECT_NEAR(image.pixels[0][c], L[c], 1e-5) << "channel " << c;  // a camera ray that escapes
    }
  }
}

// A flat diffuse floor under a map with a sun far brighter than its sky: every floor point sees the
// upper hemisphere, so it is albedo / pi x the cosine-weighted integral of the map's upper half, which
// the test sums texel by texel (each texel's cos-weighted solid angle exactly). The path tracer draws
// the sun by NEE and the sky mostly by BRDF samples: both halves of MIS are needed to get it right.
TEST_F(EnvironmentLight, AFloorUnderAnImportanceSampledMapGetsTheMapsIrradiance) {
  const uint32_t width = 32, height = 16;
  Image map = blackImage(width, height);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) {
      glm::vec3 c = y < height / 2 ? glm::vec3(0.3f, 0.5f, 1.0f) * (1.0f + 0.1f * x / width) : glm::vec3(0.4f, 0.3f, 0.2f);
      if (x == 5 && y == 3) c = glm::vec3(2000, 1500, 800);  // the sun
      map.pixels[y * width + x] = glm::vec4(c, 1);
    }
  const std::string dir = tempDir("environment-floor");
  EnvironmentOptions environment;
  environment.file = dir + "/sky.exr";
  environment.rotationDegrees = 33;  // a floor's irradiance does not depend on it
  writeExr(*environment.file, map, {});
  glm::dvec3 irradiance(0);
  for (uint32_t y = 0; y < height / 2; ++y) {
    const double s0 = std::sin(M_PI * y / height), s1 = std::sin(M_PI * (y + 1) / height);
    const double cosWeightedSolidAngle = 0.5 * (s1 * s1 - s0 * s0) * 2 * M_PI / width;
    for (uint32_t x = 0; x < width; ++x) irradiance += glm::dvec3(glm::vec3(map.pixels[y * width + x])) * cosWeightedSolidAngle;
  }
  GltfBuilder b;
  const glm::vec3 albedo(0.5f, 0.6f, 0.7f);
  b.addMesh({{-20, 0, -20}, {20, 0, -20}, {20, 0, 20}, {-20, 0, 20}}, {0, 2, 1, 0, 3, 2}, b.addMaterial(lambertMaterial(albedo)));
  b.setCamera({0, 1, 0}, 0.5f, kLookDown);
  const Image image = render(b.write(dir + "/floor.gltf"), environment, "--method pt --spp 1024", 16, 16);
  for (int c = 0; c < 3; ++c) {
    const double expected = albedo[c] / M_PI * irradiance[c];
    EXPECT_NEAR(imageMean(image, c), expected, 0.01 * expected) << "channel " << c;
  }
}

// An environment is at infinity: a scene moved 1e5 m away, or scaled by 1e-3 or 1e4, renders the same
// image under it (a sphere on a floor under a sky with a sun, every channel), as scenes with their own
// lights do (correctness_test); in the path tracer and in instant radiosity, whose light paths start on
// the disk of the scene's bounding sphere.
TEST_F(EnvironmentLight, ASceneMovedAndScaledRendersTheSameUnderIt) {
  const uint32_t width = 16, height = 8;
  Image map = blackImage(width, height);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x)
      map.pixels[y * width + x] = glm::vec4(y < height / 2 ? glm::vec3(0.3f, 0.5f, 1.0f) : glm::vec3(0.4f, 0.3f, 0.2f), 1);
  map.pixels[2 * width + 3] = glm::vec4(400, 300, 160, 1);  // the sun
  const std::string dir = tempDir("environment-moved");
  EnvironmentOptions environment;
  environment.file = dir + "/sky.exr";
  writeExr(*environment.file, map, {});
  GltfBuilder b;
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  icosphere(2, 1, false, positions, indices);
  b.addMesh(positions, indices, b.addMaterial(lambertMaterial(glm::vec3(0.8f, 0.5f, 0.2f))));
  b.addMesh({{-6, -1, -6}, {6, -1, -6}, {6, -1, 6}, {-6, -1, 6}}, {0, 2, 1, 0, 3, 2}, b.addMaterial(lambertMaterial(glm::vec3(0.5f))));
  b.setCamera({0, 1, 5}, 0.8f);
  const nlohmann::json doc = b.document();
  for (const std::string args : {"--method pt --spp 256", "--method vpl --spp 4"}) {
    SCOPED_TRACE(args);
    const Image original = render(GltfBuilder::write(doc, dir + "/scene.gltf"), environment, args, 16, 16);
    for (auto [translation, scale] : {std::pair{glm::vec3(1e5f, -3e4f, 7e4f), 1.0}, std::pair{glm::vec3(0), 1e-3},
                                      std::pair{glm::vec3(0), 1e4}}) {
      const Image moved =
          render(GltfBuilder::write(transformed(doc, translation, scale), dir + "/moved.gltf"), environment, args, 16, 16);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(imageMean(moved, c) / imageMean(original, c), 1.0, 0.01)
            << "translated by " << translation.x << ", scaled by " << scale << ", channel " << c;
    }
  }
}

// A camera looking along the centre of texel (x, y)'s direction sees that texel's colour; turned by
// the rotation, it sees the texel whose map direction is R_y(-angle) times its own.
TEST_F(EnvironmentLight, CameraRaysSeeTheTexelMitsubasConventionNamesAndTheRotationTurnsIt) {
  const uint32_t width = 8, height = 4;
  Image map = blackImage(width, height);
  for (uint32_t i = 0; i < width * height; ++i) map.pixels[i] = glm::vec4(float(i % width), float(i / width), 1, 1);
  const std::string dir = tempDir("environment-convention");
  EnvironmentOptions environment;
  environment.file = dir + "/map.exr";
  writeExr(*environment.file, map, {});
  for (const auto& [x, y] : std::vector<std::pair<uint32_t, uint32_t>>{{0, 1}, {2, 0}, {5, 2}, {7, 3}}) {
    SCOPED_TRACE("texel " + std::to_string(x) + ", " + std::to_string(y));
    const glm::vec3 d = texelCentreDirection(x, y, width, height);
    GltfBuilder b;
    b.addMesh({-d * 100.0f + glm::vec3(1, 0, 0), -d * 100.0f + glm::vec3(0, 1, 0), -d * 100.0f + glm::vec3(0, 0, 1)},
              {0, 1, 2}, b.addMaterial(lambertMaterial(glm::vec3(0.5f))));  // behind the camera
    b.setCamera({0, 0, 0}, 0.01f, turnMinusZTo(d));
    const std::string path = b.write(dir + "/view.gltf");
    const Image seen = render(path, environment, "--method pt --spp 1", 4, 4);
    EXPECT_EQ(glm::vec3(seen.pixels[5]), glm::vec3(map.pixels[y * width + x]));
    // Turned by 90 degrees, d finds the texel of R_y(-90) d = (-d.z, d.y, d.x).
    environment.rotationDegrees = 90;
    const Image turned = render(path, environment, "--method pt --spp 1", 4, 4);
    const glm::vec3 mapDir(-d.z, d.y, d.x);
    double u = std::atan2(mapDir.x, -mapDir.z) / (2 * M_PI);
    u -= std::floor(u);
    const uint32_t tx = std::min(width - 1, uint32_t(u * width)), ty = std::min(height - 1, uint32_t(std::acos(mapDir.y) / M_PI * height));
    EXPECT_EQ(glm::vec3(turned.pixels[5]), glm::vec3(map.pixels[ty * width + tx])) << "turned: texel " << tx << ", " << ty;
    // A whole turn is none.
    environment.rotationDegrees = 360;
    EXPECT_EQ(glm::vec3(render(path, environment, "--method pt --spp 1", 4, 4).pixels[5]), glm::vec3(seen.pixels[5]));
    environment.rotationDegrees = 0;
  }
}

// Radiance .hdr files (stb_image) give the same light as the EXR of the same values.
TEST_F(EnvironmentLight, AnHdrFileIsReadAsItsValues) {
  const std::string dir = tempDir("environment-hdr");
  const std::vector<float> rgb = {0.25f, 0.5f, 1.0f, 4.0f, 2.0f, 1.0f};  // 2 x 1
  EnvironmentOptions hdr;
  hdr.file = dir + "/sky.hdr";
  ASSERT_TRUE(stbi_write_hdr(hdr.file->c_str(), 2, 1, 3, rgb.data()));
  const Environment env = loadEnvironment(hdr);
  ASSERT_EQ(env.width, 2u);
  for (int i = 0; i < 2; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(env.texels[i][c], rgb[3 * i + c], 0.01 * rgb[3 * i + c]);  // RGBE
}

// The white furnace: where every surface reflects all it receives (albedo 1, Lambertian) under a
// constant environment L, L is the solution of the rendering equation, whatever the geometry, so every
// pixel is L. A box standing on a floor makes the light that reaches its foot and the floor beside it
// mostly light reflected between them: the virtual lights the environment's light paths leave must
// carry it (and the floor under the box, seen by no camera ray, is shadowed by it, which tests their
// visibility).
TEST_F(EnvironmentLight, AWhiteFurnaceIsTheEnvironmentEverywhereInEveryMethod) {
  GltfBuilder b;
  const auto white = b.addMaterial(lambertMaterial(glm::vec3(1)));
  b.addMesh({{-4, 0, -4}, {4, 0, -4}, {4, 0, 4}, {-4, 0, 4}}, {0, 2, 1, 0, 3, 2}, white);
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  icosphere(1, 0.6f, false, positions, indices);
  for (glm::vec3& p : positions) p.y = std::max(p.y, -0.3f) + 0.32f;  // a sphere cut flat, 2 cm above the floor
  b.addMesh(positions, indices, white);
  b.setCamera({0, 1.6f, 1.6f}, 0.9f, turnMinusZTo(glm::normalize(glm::vec3(0, -1.3f, -1.6f))));
  const std::string path = b.write(tempDir("environment-white-furnace") + "/scene.gltf");
  const glm::vec3 L(1.0f, 2.0f, 0.5f);
  // Spherical lights spread each light over its sphere, and where the light a point gets comes from
  // lights close by (the object's foot), part of it is lost: 2.0 % of every channel here.
  const std::vector<std::pair<std::string, double>> methods = {
      {"--method pt --spp 64", 0.015}, {"--method vpl --spp 4", 0.015}, {"--method vsl --spp 4", 0.03}, {"--method mrcs", 0.015}};
  for (const auto& [method, tolerance] : methods) {
    SCOPED_TRACE(method);
    const Image image = render(path, constant(L), method, 32, 32);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(imageMean(image, c), L[c], tolerance * L[c]) << "channel " << c;
  }
}

// The environment is one of the scene's lights: the plan's pilot runs (its light paths start from it),
// and a reference tries compensated VPLs beside the path tracer.
TEST_F(EnvironmentLight, ThePlanAndTheReferenceCountItAsALight) {
  SceneLoadOptions load;
  load.environment = constant(glm::vec3(1));
  GltfBuilder b;
  b.addMesh({{-4, 0, -4}, {4, 0, -4}, {4, 0, 4}, {-4, 0, 4}}, {0, 2, 1, 0, 3, 2}, b.addMaterial(lambertMaterial(glm::vec3(0.5f))));
  b.setCamera({0, 1, 0}, 0.5f, kLookDown);
  GpuScene scene = uploadScene(context(), loadGltf(b.write(tempDir("environment-plan") + "/floor.gltf"), load));
  EXPECT_EQ(scene.features.lights(), 1u);
  MethodRun run = runArgs(scene, "--method auto --time 2", 8, 8);
  const nlohmann::json& pilot = run.output.methodStats["auto_pilot"];
  ASSERT_TRUE(pilot.is_object()) << run.output.methodStats;
  EXPECT_GT(pilot["vertices"].get<double>(), 0) << pilot;
  ReferenceBudget budget;
  budget.iterations = 2;
  const ReferenceRender reference = renderReference(context(), pipelines(), scene, 8, 8, budget, 1, {});
  EXPECT_EQ(reference.candidates.size(), 2u) << reference.candidates;
  destroyGpuScene(context(), scene);
}

}  // namespace
}  // namespace manylight::test
