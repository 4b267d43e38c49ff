// The automatic plan's pilot: the facts about a scene that only light transport can tell, from
// cheap measurements on the device before the render, all over a small pilot image (at most
// kPilotImageSide pixels a side, the render's aspect).
//  - Light transport: a few thousand light-path vertices, exactly as instant radiosity deposits its VPLs,
//    read back and classified by the material they landed on: how much of the light reaching surfaces
//    after a bounce (indirect light) lands on glossy ones, how much light glossy surfaces would emit as
//    VPLs, and how much light survives a bounce at all (a direct-lit scene leaves little); and the camera's
//    first hits: how much of the image glossy surfaces fill.
//  - The path tracer: two independent renders of a few samples per pixel; their difference estimates its
//    noise per sample, and their time its cost, so the plan can predict its error at any time.
//  - Virtual lights: clamped VPLs at the clamp the render would use, with small shadow maps: the share of
//    the energy clamping removes (for a fixed c it does not depend on the light count: each VPL's expected
//    residual scales as 1/N), and the time of each stage per light and per pair; and a few VPLs seen through
//    shadow maps and shadow rays both: the share of the energy the maps get wrong (light leaks).
#pragma once
#include "gpu/programs.h"
#include "render/render_output.h"
#include "render/auto/candidates.h"
#include "render/settings/render_settings.h"
#include "scene/gpu_scene.h"

namespace manylight {

constexpr uint32_t kPilotImageSide = 48;
constexpr uint32_t kClampPilotLights = 1024;        // the clamping image's VPLs at most
constexpr uint32_t kClampPilotMapSize = 16;         // its shadow maps' side: clamping needs no sharp shadows
constexpr uint32_t kVisibilityPilotLights = 256;    // VPLs compared between shadow maps and rays
constexpr uint32_t kPathTracerPilotSpp = 16;        // each of the two path-traced pilot images

struct LightPathFacts {
  uint64_t vertices = 0;           // light-path vertices deposited
  double glossyIndirectShare = 0;  // of the flux arriving at vertices after a bounce: on glossy surfaces
  double glossyLitShare = 0;       // of every vertex's flux: on glossy surfaces (VPLs with a glossy lobe)
  double indirectToDirect = 0;     // flux arriving after a bounce over flux arriving straight from the lights
  double glossyPixelShare = 0;     // of the pilot image's pixels that hit the scene: on glossy surfaces
};

struct PathTracerFacts {
  double relMsePerSample = 0;  // relMSE of a 1-spp image (that of an N-spp image is this / N)
  double msPerPixelSample = 0;  // wall time of one sample of one pixel
  Image images[2];              // the two pilot images: an unbiased estimate of the pilot's pixels
};

// A candidate's pilot: kCandidatePilotRenders independent renders of its settings over the pilot image,
// their two halves' means (the even renders', the odd ones': two independent images, as the path
// tracer's pilot has), and the GPU time one render of the full image would take (the passes over pixels
// scaled to its pixels, those over lights as they are). Four renders rather than two: a light set's noise
// is shared by all the pixels it reaches, so each render is one draw of it. On the concert hall (16
// compensated renders at 64x48, each pixel against the 900-s reference) pairs read one render's relMSE as
// 0.026-0.061 where all 16 read 0.042, fours as 0.034-0.056.
constexpr uint32_t kCandidatePilotRenders = 4;
struct CandidatePilot {
  std::vector<Image> renders;
  Image images[2];
  double renderMs = 0;
};

// The many-light stages' cost, from the clamped pilot render: what a render of other sizes would take.
struct VirtualLightCost {
  double mapMsPerLightTexel = 0;  // render_shadow_maps per light and texel of its map
  double gatherMsPerPair = 0;     // gather_vpls per (pixel sample, light) pair
  double primaryMsPerPixel = 0;   // trace_primary per pixel sample
};

struct PilotFacts {
  bool ran = false;
  LightPathFacts paths;
  PathTracerFacts pathTracer;
  VirtualLightCost cost;
  double clampRemovedShare = -1;  // of the clamped pilot image's energy; < 0 when not measured
  float clamp = 0;                // the c it was measured at
  double shadowMapErrorShare = -1;  // |maps - rays| energy over the image's; < 0 when not measured
  // The plan's check: each candidate's predicted error and time (candidates.h), and the budget they are
  // compared in; empty when the check did not run.
  std::vector<CandidateEstimate> candidates;
  CandidateBudget candidateBudget;
  double gpuMs = 0, wallMs = 0;
  uint32_t submissions = 0;
};

// Where the user set no time, the plan's render takes at least this many times the pilot's: the pilot is
// then at most a quarter of the plan's time. Its renders are not reused, so where the path tracer wins,
// the plan's error is at most 4/3 of the path tracer's given the plan's whole time.
constexpr double kRenderTimePerPilotTime = 3;

// What a render's --time leaves after the pilot took its part (the time counts the whole plan), at least
// a millisecond: one iteration.
double timeLeftAfterPilotMs(double seconds, const PilotFacts& pilot);

// A light-path vertex's lobe counts as glossy as the scene analysis counts a material (scene_features.h):
// a specular lobe (metallic or specular > 0) with GGX alpha <= kGlossyRoughness^2 along some axis.
bool glossyLobe(float metallic, float specular, glm::vec2 alpha);

// At most kPilotImageSide pixels a side, with the aspect of width x height.
glm::uvec2 pilotImageSize(uint32_t width, uint32_t height);

// The transport pilot: `lights` vertices from light paths of seed `seed`, and the camera's first hits of
// the pilot image of a width x height render.
LightPathFacts measureTransport(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights,
                                uint32_t width, uint32_t height, uint32_t seed, PilotFacts& timing);

// `lightSampler`: the user's --light-sampler, as the planned path tracer would run it.
PathTracerFacts measurePathTracer(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t width,
                                  uint32_t height, uint32_t seed, LightSampler lightSampler, PilotFacts& timing);

// `settings` (a many-light method's), rendered kCandidatePilotRenders times over the pilot image of its
// frame, render i with the seeds iterationSeed(seed, i).
CandidatePilot measureCandidate(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene,
                                const RenderSettings& settings, PilotFacts& timing);

// The virtual-light pilot: min(lights, kClampPilotLights) VPLs clamped at `c` (+inf: unclamped) into
// pilot.clampRemovedShare and pilot.cost; kVisibilityPilotLights VPLs through maps of `mapSize` and rays
// into pilot.shadowMapErrorShare.
void measureVirtualLights(VulkanContext& ctx, PipelineLibrary& pipelines, GpuScene& scene, uint32_t lights, float c,
                          uint32_t mapSize, uint32_t width, uint32_t height, uint32_t seed, PilotFacts& pilot);

}  // namespace manylight
