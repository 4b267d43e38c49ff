// The biases that outside references found, each with the test that would have caught it:
// images that change when the whole scene moves or scales, VPL estimates checked per colour channel
// against closed forms, and light that must not reach the inside of a closed box.
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "render/auto/decide_plan.h"
#include "render/pt/path_tracer.h"
#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "scene_builder.h"
#include "test_support.h"

namespace manylight::test {
namespace {

using json = nlohmann::json;

// An open set (floor, two walls of different colours, a box) lit by one punctual light of `type`.
json punctualLitSet(const std::string& type) {
  GltfBuilder b;
  int white = b.addMaterial(lambertMaterial({0.8f, 0.8f, 0.8f}));
  int teal = b.addMaterial(lambertMaterial({0.1f, 0.6f, 0.5f}));
  int orange = b.addMaterial(lambertMaterial({0.9f, 0.4f, 0.1f}));
  b.addMesh({{-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2}}, {0, 2, 1, 0, 3, 2}, white);          // floor, up
  b.addMesh({{-2, 0, -2}, {2, 0, -2}, {2, 2, -2}, {-2, 2, -2}}, {0, 1, 2, 0, 2, 3}, teal);         // back wall
  b.addMesh({{-2, 0, 2}, {-2, 0, -2}, {-2, 2, -2}, {-2, 2, 2}}, {0, 1, 2, 0, 2, 3}, orange);       // left wall
  std::vector<glm::vec3> cube;
  std::vector<uint32_t> idx;
  for (int face = 0; face < 6; ++face) {  // a 0.6 m cube resting on the floor
    int axis = face / 2;
    float sign = face % 2 ? 1.f : -1.f;
    glm::vec3 n(0), u(0), v(0);
    n[axis] = sign;
    u[(axis + 1) % 3] = 0.3f;
    v[(axis + 2) % 3] = 0.3f;
    if (sign < 0) std::swap(u, v);
    glm::vec3 c = glm::vec3(0.3f, 0.3f, -0.6f) + n * 0.3f;
    uint32_t base = uint32_t(cube.size());
    for (glm::vec3 p : {c - u - v, c + u - v, c + u + v, c - u + v}) cube.push_back(p);
    idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  b.addMesh(cube, idx, white);
  if (type == "point") b.addPointLight({-1.5f, 1.6f, -1.5f}, {1, 0.9f, 0.8f}, 3);
  if (type == "spot")
    b.addLight({{"type", "spot"}, {"color", {1, 1, 1}}, {"intensity", 8},
                {"spot", {{"innerConeAngle", 0.3}, {"outerConeAngle", 0.7}}}},
               {0.5f, 2.5f, 0.5f}, kLookDown);
  if (type == "directional")
    b.addLight({{"type", "directional"}, {"color", {1, 1, 1}}, {"intensity", 2}}, {0, 3, 0},
               {-0.35f, 0.2f, 0.1f, 0.91f});
  b.setCamera({1.5f, 1.4f, 2.8f}, 0.9f, 0.45f);
  return b.document();
}

enum class Variant { PathTracer, VplRays, VplShadowMaps, VplCompensated, Vsl, RowColumn, Lightcuts, StochasticLightcuts };

const char* variantName(Variant m) {
  switch (m) {
    case Variant::PathTracer: return "pt";
    case Variant::VplRays: return "vpl (rays)";
    case Variant::VplShadowMaps: return "vpl (shadow maps)";
    case Variant::Vsl: return "vsl";
    case Variant::RowColumn: return "mrcs";
    case Variant::Lightcuts: return "lightcuts";
    case Variant::StochasticLightcuts: return "stochastic lightcuts";
    default: return "vpl compensated";
  }
}

Method manyLightPreset(Variant v) {
  switch (v) {
    case Variant::Vsl: return Method::Vsl;
    case Variant::RowColumn: return Method::RowColumn;
    case Variant::Lightcuts: return Method::Lightcuts;
    case Variant::StochasticLightcuts: return Method::StochasticLightcuts;
    default: return Method::Vpl;
  }
}

class Correctness : public GpuTest {};

// Every method with small, fixed settings: 32 spp for the path tracer, 256 VPLs for the others.
RenderOutput render(const std::string& path, Variant method, uint32_t size, uint32_t seed = 1, int camera = -1) {
    SceneLoadOptions options;
    options.camera = camera;
    GpuScene scene = uploadScene(context(), loadGltf(path, options));
    RenderSettings s = presetSettings(Method::PathTracer);
    s.frame.seed = seed;
    if (method == Variant::PathTracer) {
      s.frame.samplesPerPixel = 32;
    } else {
      s = manyLightSettings(256, manyLightPreset(method));
      s.frame.seed = seed;
      s.manyLight.direct.samples = 4;
      bool maps = method == Variant::VplShadowMaps || method == Variant::Vsl;
      s.manyLight.visibility.mode = maps ? VplVisibility::ShadowMap : VplVisibility::Ray;
      s.manyLight.compensation.enabled = method == Variant::VplCompensated;
      // (Spheres: radii relative to the lights' spacing, scale-free like the rest.) Row-column sampling
      // with more columns than lights (every light its own cluster): its rows, near field (whose radius
      // follows the clamp, which follows the area), columns and near mirrors must be as invariant as the
      // rest. With fewer columns a rounding difference in the rows may move a cluster's boundary, a
      // different draw of the same unbiased estimate (64 columns: means 0.7-1.6 % apart when the corner
      // light is scaled by 1e-3, 0.05 or 1e4, with the near field or without).
      s.manyLight.rowColumn.rows = 64;
      s.manyLight.rowColumn.columns = 4096;
      // Both lightcuts with cuts of every light, refined through bounds that depend on every distance
      // and angle: a bound of 0 where light is, at some scale or place, would lose that light. With
      // smaller cuts, rounding moves a light across a bin of the tree or breaks a tie between two
      // clusters' bounds: another draw of the same estimate (the Cornell box scaled by 0.05: lightcuts'
      // channel means 0.8 % apart at 2 %; stochastic lightcuts' images 3-5 % apart in RMSE at 16
      // clusters, their noise).
      s.manyLight.lightcuts.cutError = 0.0f;
      s.manyLight.lightcuts.maxCut = 4096;
      s.manyLight.stochasticCuts.cutSize = 1024;
    }
    RenderOutput out = renderSettings(scene, s, size, size);
    destroyGpuScene(context(), scene);
    expectCleanRender(out);
    return out;
}

// Moving or scaling a whole scene must not change its image. The same seed draws the same random numbers,
// so the two images differ only where rounding sends a ray elsewhere: every channel's mean must agree to
// 0.5 % and the images to a relative RMSE of 2 %. Before the fix (shadow rays to area lights shortened by
// 1e-4 of their length while their origins moved by 256 ulps) the Cornell box translated by 1e5 kept
// 0.77 of its red light, and scaled by 0.05 kept 0.69; far-off scenes also kept only float precision.
void expectSameImage(const Image& moved, const Image& base, const std::string& what) {
  for (int c = 0; c < 3; ++c) {
    double a = imageMean(moved, c), b = imageMean(base, c);
    EXPECT_NEAR(a / b, 1.0, 5e-3) << what << ", channel " << c << ": mean " << a << " against " << b;
  }
  EXPECT_LT(rmse(moved, base) / imageMean(base), 0.02) << what;
}

struct Placement {
  glm::vec3 translation;
  double scale;
};
const Placement kPlacements[] = {{{1e5f, -3e4f, 7e4f}, 1.0}, {{0, 0, 0}, 1e-3}, {{0, 0, 0}, 0.05}, {{-40, 10, 5}, 1e4}};

const std::vector<Variant> kAllMethods = {Variant::PathTracer, Variant::VplRays,   Variant::VplShadowMaps,
                                         Variant::VplCompensated, Variant::Vsl,  Variant::Lightcuts,
                                         Variant::StochasticLightcuts};

void checkInvariance(const json& doc, const std::string& name, int camera, uint32_t size,
                     const std::vector<Variant>& methods = kAllMethods) {
  std::string dir = tempDir("correctness-invariance-" + name);
  std::string basePath = GltfBuilder::write(doc, dir + "/base.gltf");
  for (Variant method : methods) {
    Image base = render(basePath, method, size, 1, camera).image;
    ASSERT_GT(imageMean(base), 0.0) << name;
    for (const Placement& p : kPlacements) {
      std::string path = GltfBuilder::write(transformed(doc, p.translation, p.scale), dir + "/moved.gltf");
      std::string what = name + ", " + variantName(method) + ", translated by (" + std::to_string(p.translation.x) +
                         ", ...), scaled by " + std::to_string(p.scale);
      expectSameImage(render(path, method, size, 1, camera).image, base, what);
    }
  }
}

// The automatic plan's facts are shares and relative errors, its clamp N / (pi A): moving or scaling the
// scene must change none of them, nor the plan made from them. The pilot's timings differ from run to
// run whatever the scene, so the moved scene is planned again with the first one's timings: what is left
// to differ is only what the scene's position and units could change.
void expectSamePlan(const std::string& path, const json& doc, const std::string& name) {
  const std::string dir = tempDir("correctness-plan-" + name);
  RenderSettings options = parseRenderSettings("--method auto --lights 1024 --width 32 --height 32");
  auto pilotOf = [&](const std::string& gltf, AutoPlan& plan, SceneFeatures& features) {
    GpuScene scene = uploadScene(context(), loadGltf(gltf));
    PilotFacts pilot;
    plan = decidePlan(options, context(), pipelines(), scene, pilot);
    features = scene.features;
    destroyGpuScene(context(), scene);
    return pilot;
  };
  AutoPlan basePlan;
  SceneFeatures baseFeatures;
  const PilotFacts base = pilotOf(path, basePlan, baseFeatures);
  ASSERT_TRUE(base.ran) << name;
  for (const Placement& p : kPlacements) {
    SCOPED_TRACE(name + " translated by (" + std::to_string(p.translation.x) + ", ...), scaled by " + std::to_string(p.scale));
    AutoPlan movedPlan;
    SceneFeatures movedFeatures;
    PilotFacts moved = pilotOf(GltfBuilder::write(transformed(doc, p.translation, p.scale), dir + "/moved.gltf"),
                               movedPlan, movedFeatures);
    auto expectShare = [](double a, double b, const char* what) { EXPECT_NEAR(a, b, 0.02 + 0.05 * std::abs(b)) << what; };
    expectShare(moved.paths.glossyIndirectShare, base.paths.glossyIndirectShare, "glossy indirect share");
    expectShare(moved.paths.glossyLitShare, base.paths.glossyLitShare, "glossy lit share");
    expectShare(moved.paths.indirectToDirect, base.paths.indirectToDirect, "indirect to direct");
    expectShare(moved.paths.glossyPixelShare, base.paths.glossyPixelShare, "glossy pixel share");
    expectShare(moved.clampRemovedShare, base.clampRemovedShare, "share clamping removes");
    expectShare(moved.shadowMapErrorShare, base.shadowMapErrorShare, "share shadow maps get wrong");
    expectShare(moved.pathTracer.relMsePerSample, base.pathTracer.relMsePerSample, "path tracer relMSE per sample");
    moved.pathTracer.msPerPixelSample = base.pathTracer.msPerPixelSample;
    moved.cost = base.cost;
    ASSERT_EQ(moved.candidates.size(), base.candidates.size());
    moved.candidateBudget = base.candidateBudget;
    for (size_t i = 0; i < base.candidates.size(); ++i) {
      CandidateEstimate& c = moved.candidates[i];
      const CandidateEstimate& b = base.candidates[i];
      c.renderMs = b.renderMs;
      if (c.settings.method == Method::PathTracer) {  // its samples a pixel are those of the budget's time
        c.settings = b.settings;
        c.name = b.name;
        c.varianceRelMse = moved.pathTracer.relMsePerSample / c.settings.frame.samplesPerPixel.value_or(1);
      } else {
        expectShare(c.varianceRelMse, b.varianceRelMse, "candidate's variance");
        expectShare(c.biasRelMse, b.biasRelMse, "candidate's bias");
      }
    }
    EXPECT_EQ(formatRenderArguments(planRender(movedFeatures, moved, options).settings),
              formatRenderArguments(basePlan.settings));
  }
}

TEST_F(Correctness, TheAutomaticPlanIsTheSameAnywhereAndAtAnyScale) {
  expectSamePlan(kCornerLight, readJson(kCornerLight), "corner-light");  // glossy, a point light: VSLs
  expectSamePlan(kCornell, readJson(kCornell), "cornell");
}

TEST_F(Correctness, AreaLitCornellBoxIsTheSameAnywhereAndAtAnyScale) {
  checkInvariance(readJson(kCornell), "cornell", 1, 16);
}

TEST_F(Correctness, PunctualLightsGiveTheSameImageAnywhereAndAtAnyScale) {
  for (const char* type : {"point", "spot", "directional"}) checkInvariance(punctualLitSet(type), type, -1, 16);
}

// The caustics stage (caustics.h) aims its particles at the casters' bounding sphere and splats them
// through the camera's projection: the corner-light scene's mirror box casts them, in every many-light
// method here, and its image must not change either. (Not the path tracer, which has no caustics
// stage: at one sample per pixel its image of this scene is ruled by a few paths to the hot corner,
// which rounding sends elsewhere, and differs by more than the tolerance when scaled by 1e-3.)
TEST_F(Correctness, LightTracedCausticsAreTheSameAnywhereAndAtAnyScale) {
  checkInvariance(readJson(kCornerLight), "corner-light", -1, 16,
                  {Variant::VplRays, Variant::VplShadowMaps, Variant::VplCompensated, Variant::Vsl, Variant::RowColumn,
                   Variant::Lightcuts, Variant::StochasticLightcuts});
}

// A shadow ray's end point is offset like its origin, wherever the scene's centre is: here the room sits
// 200 m from a distant speck, so its coordinates (relative to the centre of the bounds) are large and a
// fixed shortening of 1e-4 of the ray would be shorter than the 256-ulp offsets. The room's image must
// not change when the speck is added.
TEST_F(Correctness, ShadowRaysMissTheirEmitterFarFromTheSceneCentre) {
  json doc = readJson(kCornell);
  std::string dir = tempDir("correctness-far-from-centre");
  std::string basePath = GltfBuilder::write(doc, dir + "/base.gltf");
  // A tiny triangle 200 m away: the room is then 100 m from the centre of the bounds, where 256 ulps
  // are 2 mm and a 1e-4 shortening of a 2 m shadow ray is 0.2 mm.
  GltfBuilder b;
  b.addMesh({{200, 0, 0}, {200.01f, 0, 0}, {200, 0.01f, 0}}, {0, 1, 2}, b.addMaterial(lambertMaterial({0.5f, 0.5f, 0.5f})));
  json extra = b.document();
  // Append the speck's buffer, view, accessors, mesh and node to the Cornell box.
  size_t buffers = doc["buffers"].size(), views = doc["bufferViews"].size(), accessors = doc["accessors"].size();
  size_t meshes = doc["meshes"].size(), materials = doc["materials"].size();
  for (json v : extra["bufferViews"]) v["buffer"] = buffers, doc["bufferViews"].push_back(v);
  for (json a : extra["accessors"]) a["bufferView"] = a["bufferView"].get<size_t>() + views, doc["accessors"].push_back(a);
  for (json m : extra["meshes"]) {
    for (json& p : m["primitives"]) {
      for (auto& [k, v] : p["attributes"].items()) v = v.get<size_t>() + accessors;
      p["indices"] = p["indices"].get<size_t>() + accessors;
      p["material"] = p["material"].get<size_t>() + materials;
    }
    doc["meshes"].push_back(m);
  }
  for (json m : extra["materials"]) doc["materials"].push_back(m);
  for (json buf : extra["buffers"]) doc["buffers"].push_back(buf);
  doc["nodes"].push_back({{"mesh", meshes}});
  doc["scenes"][doc.value("scene", 0)]["nodes"].push_back(doc["nodes"].size() - 1);
  std::string farPath = GltfBuilder::write(doc, dir + "/far.gltf");
  for (Variant method : {Variant::PathTracer, Variant::VplRays}) {
    Image base = render(basePath, method, 16, 1, 1).image;
    Image far = render(farPath, method, 16, 1, 1).image;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(imageMean(far, c) / imageMean(base, c), 1.0, 0.01) << variantName(method) << ", channel " << c;
  }
}

// A white furnace for the VPL estimator, in colour. Inside a closed sphere every point sees every patch
// with the same geometry term, G = 1 / (4 R^2), so the radiance of a Lambertian sphere made of two
// hemispheres of albedos a1 and a2 (per channel), both emitting Le, is L_i = Le + a_i S with
// S = Le / (1 - (a1 + a2) / 2), the mean radiance of the two halves. The camera sees both halves; VPLs
// (no clamping, shadow rays) and the path tracer must give L_i per channel, within 2.5 % (the
// icosphere is not quite a sphere, and the estimate is noisy). A light-path throughput or RR probability
// applied to the wrong channel shows up here as a colour-dependent error.
TEST_F(Correctness, TwoAlbedoFurnaceSphereIsRightInEveryChannel) {
  const glm::vec3 a1(0.2f, 0.3f, 0.8f), a2(0.8f, 0.8f, 0.8f);
  const float Le = 0.5f;
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  icosphere(3, 1.0f, true, positions, indices);
  std::vector<uint32_t> upper, lower;
  for (size_t t = 0; t < indices.size(); t += 3) {
    glm::vec3 c = positions[indices[t]] + positions[indices[t + 1]] + positions[indices[t + 2]];
    auto& half = c.y > 0 ? upper : lower;
    half.insert(half.end(), {indices[t], indices[t + 1], indices[t + 2]});
  }
  GltfBuilder b;
  b.addMesh(positions, upper, b.addMaterial(lambertMaterial(a1, glm::vec3(Le))));
  b.addMesh(positions, lower, b.addMaterial(lambertMaterial(a2, glm::vec3(Le))));
  b.setCamera({0, 0, 0.3f}, 1.2f);  // looking along -z at the equator: both halves in view
  std::string path = b.write(tempDir("correctness-furnace") + "/two-albedo.gltf");

  glm::vec3 S = glm::vec3(Le) / (1.0f - (a1 + a2) * 0.5f);
  for (Variant method : {Variant::VplRays, Variant::PathTracer}) {
    SceneLoadOptions options;
    GpuScene scene = uploadScene(context(), loadGltf(path, options));
    RenderSettings s = presetSettings(Method::PathTracer);
    s.frame.samplesPerPixel = 64;
    if (method != Variant::PathTracer) {
      s = manyLightSettings(4096);
      s.manyLight.clamp.clamp = Clamp{ClampMode::Off};
      s.manyLight.visibility.mode = VplVisibility::Ray;
      s.frame.samplesPerPixel = 4;
    }
    RenderOutput out = renderSettings(scene, s, 16, 16);
    destroyGpuScene(context(), scene);
    expectCleanRender(out);
    // Which half each pixel sees follows from its camera ray; compare each half's mean with L_i.
    SceneCamera cam = loadGltf(path).camera;
    gpu::Camera c = makeCamera(cam, Film::whole(16, 16));
    glm::dvec3 sum[2] = {glm::dvec3(0), glm::dvec3(0)};
    int count[2] = {0, 0};
    for (uint32_t y = 0; y < 16; ++y)
      for (uint32_t x = 0; x < 16; ++x) {
        glm::vec2 ndc = (glm::vec2(x, y) + 0.5f) / 16.0f * 2.0f - 1.0f;
        glm::vec3 d = glm::normalize(c.forward + ndc.x * c.tanHalfFovY * c.aspect * c.right - ndc.y * c.tanHalfFovY * c.up);
        // Where the ray meets the unit sphere: o + t d, |o + t d| = 1.
        glm::vec3 o = c.position;
        float bq = glm::dot(o, d), t = -bq + std::sqrt(bq * bq - glm::dot(o, o) + 1);
        float hitY = o.y + t * d.y;
        if (std::abs(hitY) < 0.15f) continue;  // pixels on the seam see both halves
        int half = hitY > 0 ? 0 : 1;
        sum[half] += glm::dvec3(out.image.pixels[y * 16 + x]);
        count[half]++;
      }
    for (int half = 0; half < 2; ++half) {
      ASSERT_GT(count[half], 10) << "the camera must see both halves";
      glm::vec3 expected = glm::vec3(Le) + (half == 0 ? a1 : a2) * S;
      glm::dvec3 mean = sum[half] / double(count[half]);
      for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(mean[ch] / expected[ch], 1.0, 0.025)
            << variantName(method) << ", half " << half << ", channel " << ch << ": " << mean[ch] << " against " << expected[ch];
    }
  }
}

// A camera inside a closed box, the only light outside it: nothing may reach the inside. With shadow
// rays every method gives exactly 0; shadow maps leak (a texel's ray passes beside the outline that the
// receiver's direction grazes: docs/methods/vpl.md, "What shadow maps cannot see"), --visibility compare must account
// for all of that light, and hybrid visibility must remove most of it.
TEST_F(Correctness, ClosedBoxLitFromOutsideStaysDark) {
  GltfBuilder b;
  int white = b.addMaterial(lambertMaterial({0.8f, 0.8f, 0.8f}));
  std::vector<glm::vec3> room, box;
  std::vector<uint32_t> roomIdx, boxIdx;
  icosphere(2, 3.0f, true, room, roomIdx);   // the room: a sphere around everything
  icosphere(1, 0.4f, true, box, boxIdx);      // the closed "box": a convex shell, seen from inside
  b.addMesh(room, roomIdx, white);
  b.addMesh(box, boxIdx, white);
  b.addPointLight({1.5f, 1.5f, 0.5f}, {1, 1, 1}, 10);
  b.setCamera({0, 0, 0.1f}, 1.4f);
  std::string path = b.write(tempDir("correctness-closed-box") + "/closed.gltf");
  // Exactly 0 but for rays that slip through the shell's shared edges (Moller-Trumbore is not
  // watertight): the path tracer measured < 1e-6 and VPLs with shadow rays 5.0e-6, against pixels of
  // order 1 outside; shadow maps leak 1e-2 to 1 here.
  for (Variant method : {Variant::PathTracer, Variant::VplRays, Variant::VplCompensated}) {
    Image image = render(path, method, 16).image;
    EXPECT_LT(imageMean(image), 1e-4) << variantName(method) << ": light reached the inside of a closed box";
  }
  SceneLoadOptions options;
  GpuScene scene = uploadScene(context(), loadGltf(path, options));
  RenderSettings s = manyLightSettings(256);
  s.manyLight.visibility.mode = VplVisibility::Compare;
  RenderOutput out = renderSettings(scene, s, 16, 16);
  // Hybrid visibility traces a ray wherever the map's footprint disagrees: the leak must fall by more
  // than 10x (measured on scenes/closed-box.gltf: 17x at 32^2).
  s.manyLight.visibility.mode = VplVisibility::Hybrid;
  RenderOutput hybrid = renderSettings(scene, s, 16, 16);
  destroyGpuScene(context(), scene);
  expectCleanRender(hybrid);
  EXPECT_GT(imageMean(out.image), 0.0) << "shadow maps are expected to leak into this shell";
  EXPECT_LT(imageMean(hybrid.image), 0.1 * imageMean(out.image)) << "hybrid visibility must remove most of the leak";
  double leaked = imageMean(out.image) * 3 * 16 * 16;  // the image's energy (sum of r + g + b)
  EXPECT_GE(out.methodStats["visibility_ray_energy"].get<double>(), 0.0);
  EXPECT_NEAR(out.methodStats["visibility_energy_moved"].get<double>(), leaked, 1e-2 * leaked + 1e-6)
      << "the comparison must account for all the light the shadow maps let in";
  if (leaked > 0) {
    EXPECT_GT(out.methodStats["visibility_mean_abs_difference"].get<double>(), 0.0);
  }
}

// The many-light presets at their defaults on scenes/closed-box.gltf (a camera inside a closed box, the
// light outside): their default visibility, shadow rays, lets nothing in; the shadow maps that were the
// default give a mean of 0.61 / 0.48 / 0.45 there (1024 VPLs at 32 x 32).
TEST_F(Correctness, TheManyLightDefaultsLetNoLightIntoTheClosedBox) {
  GpuScene scene = uploadScene(context(), loadGltf(scenePath("closed-box.gltf")));
  for (const char* args : {"--method vpl --lights 256", "--method vpl --lights 256 --compensate",
                           "--method vsl --lights 256", "--method mrcs --lights 1024"}) {
    MethodRun run = runArgs(scene, args, 16, 16);
    expectCleanRender(run.output);
    EXPECT_LT(imageMean(run.output.image), 1e-6) << args << ": light reached the inside of a closed box";
  }
  MethodRun maps = runArgs(scene, "--method vpl --lights 256 --visibility shadow-map", 16, 16);
  destroyGpuScene(context(), scene);
  EXPECT_GT(imageMean(maps.output.image), 1e-3) << "shadow maps are expected to leak here: the test would not see a leak";
}

}  // namespace
}  // namespace manylight::test
