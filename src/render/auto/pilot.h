// The automatic plan's pilot (issue 13): the facts about a scene that only light transport can tell, from
// two cheap measurements on the device before the render.
//  - Light transport: a few thousand light-path vertices, exactly as instant radiosity deposits its VPLs,
//    read back and classified by the material they landed on: how much of the light reaching surfaces
//    after a bounce (indirect light) lands on glossy ones, how much light glossy surfaces would emit as
//    VPLs, and how much light survives a bounce at all (a direct-lit scene leaves little); and the camera's
//    first hits over a small image: how much of the image glossy surfaces fill.
//  - Clamping: a small image (at most kPilotImageSide pixels a side, the render's aspect) of clamped VPLs
//    at the clamp the render would use: the share of the image's energy that clamping removes. For a fixed
//    c this share does not depend on the light count (each VPL's expected residual scales as 1/N), so a
//    pilot with few lights measures the render's.
#pragma once
#include "gpu_scene.h"
#include "programs.h"
#include "render_output.h"

namespace manylight {

constexpr uint32_t kDefaultPilotLights = 2048;
constexpr uint32_t kPilotImageSide = 48;
constexpr uint32_t kClampPilotLights = 1024;  // the clamping image's VPLs at most

struct LightPathFacts {
  uint64_t vertices = 0;           // light-path vertices deposited
  double glossyIndirectShare = 0;  // of the flux arriving at vertices after a bounce: on glossy surfaces
  double glossyLitShare = 0;       // of every vertex's flux: on glossy surfaces (VPLs with a glossy lobe)
  double indirectToDirect = 0;     // flux arriving after a bounce over flux arriving straight from the lights
  double glossyPixelShare = 0;     // of the pilot image's pixels that hit the scene: on glossy surfaces
};

struct PilotFacts {
  bool ran = false;
  LightPathFacts paths;
  double clampRemovedShare = -1;  // of the clamped pilot image's energy; < 0 when not measured
  float clamp = 0;                // the c it was measured at
  double gpuMs = 0, wallMs = 0;
  uint32_t submissions = 0;
};

// A light-path vertex's lobe counts as glossy as the scene analysis counts a material (scene_features.h):
// a specular lobe (metallic or specular > 0) with GGX alpha <= kGlossyRoughness^2 along some axis.
bool glossyLobe(float metallic, float specular, glm::vec2 alpha);

// The transport pilot: `lights` vertices from light paths of seed `seed`, and the camera's first hits of a
// pilot image (pilotImageSize) of a width x height render.
LightPathFacts measureTransport(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights,
                                uint32_t width, uint32_t height, uint32_t seed, PilotFacts& timing);
// At most kPilotImageSide pixels a side, with the aspect of width x height.
glm::uvec2 pilotImageSize(uint32_t width, uint32_t height);

// The clamping pilot: a clamped VPL render of min(lights, kClampPilotLights) VPLs at clamp `c`, of
// pilotImageSize(width, height). Returns the share of its energy clamping removed.
double measureClampedShare(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights, float c,
                           uint32_t width, uint32_t height, uint32_t seed, PilotFacts& timing);

}  // namespace manylight
