// Lightcuts (Walter et al. 2005): the light tree over a light set, and the per-pixel cuts that
// gather_cuts refines in it.
#ifndef MANYLIGHT_LIGHT_TREE_TYPES_H
#define MANYLIGHT_LIGHT_TREE_TYPES_H

#include "lib/shared_prelude.h"
#include "many_light/vpl_types.h"

GPU_NAMESPACE_BEGIN

// A node's `left` where it is a leaf: the node is its representative light alone.
GPU_CONST LIGHT_TREE_LEAF = 0xffffffffu;

// A cluster of lights: its bounds, its representative, and the sums its error bound is made of. A light
// i of it contributes Phi_i f_i(incident -> toX) min{c, f_x G} at a receiver x, and with the BRDF's
// bounds (light_cuts.glsl)
//     Phi_i f_i cos_i <= diffuse_i cos_i + specular_i,
//     diffuse_i = Phi_i (1 - metallic) baseColor / pi,  specular_i = Phi_i F_i / (4 pi alpha_x alpha_y cos_in),
// (cos_in: of the light's incident direction; F_i: light_cuts.glsl's fresnelBound at cos_in; 0 for a
// light that emits through its diffuse lobe only),
// so the node keeps the sums of both over its lights. The specular lobe falls off away from the light's
// mirror direction r_i (its incident direction reflected about its normal): toward a direction at angle
// phi from r_i, GGX's D is at most D_max min{1, alpha_max^4 / sin^4(phi / 2)} (light_cuts.glsl), so the
// node also keeps the sum of specular_i alpha_max,i^4 and a cone around its lights' r_i.
struct LightTreeNode {
  vec3 boundsMin;
  uint left;            // child node, or LIGHT_TREE_LEAF
  vec3 boundsMax;
  uint right;           // child node (a leaf: the light's index in the light set, as `representative`)
  vec3 coneAxis;        // every light's shading normal lies within acos(coneCos) of it
  float coneCos;        // -1: any direction
  vec3 diffuseBound;    // sum of diffuse_i
  float weight;         // sum of the lights' flux (r + g + b): the representative stands for weight / its own
  vec3 specularBound;   // sum of specular_i
  uint representative;  // a light of the cluster, in the light set, drawn in proportion to its weight
  vec3 specularTail;    // sum of specular_i alpha_max,i^4
  float mirrorCos;      // the r_i of every light with a specular lobe lie within acos(mirrorCos) of mirrorAxis
  vec3 mirrorAxis;
  float pad;
};
GPU_SIZE(LightTreeNode, 112)

// One cluster of a pixel's cut: its node, what its representative contributes per unit of weight
// (times the node's weight: the cluster's estimate), and the bound on the cluster's contribution.
struct CutEntry {
  uint node;
  vec3 unit;
  vec3 bound;
};
GPU_SIZE(CutEntry, 28)

// A pixel's cut while it is refined: its clusters are a max-heap on luminance(bound), `estimate` their
// estimates' sum.
struct CutState {
  vec3 estimate;
  uint size;   // clusters in the cut; 0: not started
  uint done;   // 1: every cluster's bound is below the error bound, or the cut is at its largest
  uint pad0, pad1, pad2;
};
GPU_SIZE(CutState, 32)

// gather_cuts passes.
GPU_CONST CUT_START = 0u;   // a cut of the root (lightcuts: its representative evaluated; stochastic
                            // lightcuts: the whole cut chosen, by the bounds alone)
GPU_CONST CUT_REFINE = 1u;  // lightcuts: up to CUT_REFINE_STEPS refinements of the largest bound's cluster
GPU_CONST CUT_FINISH = 2u;  // lightcuts: the cut's estimate into the image, its bound into the bound layer
GPU_CONST CUT_SAMPLE = 3u;  // stochastic lightcuts: CUT_SAMPLE_STEPS clusters a light drawn, into the image

// Refinements per gather_cuts dispatch: each a shadow ray's traversal and two heap walks, within
// llvmpipe's 65535 loop iterations per invocation (trace_primary's 16 shadow rays, likewise).
GPU_CONST CUT_REFINE_STEPS = 16u;
// Clusters per CUT_SAMPLE dispatch: each a walk down the tree and a shadow ray.
GPU_CONST CUT_SAMPLE_STEPS = 16u;

GPU_CONST SPEC_STOCHASTIC_CUTS = 6u;  // gather_cuts: stochastic lightcuts (Yuksel 2019)

// gather_cuts.comp: each receiver's cut over the light tree, kept in `cuts` between dispatches.
struct CutPush {
  DeviceAddress scene;
  DeviceAddress hits;       // PrimaryHit[], pixels [pixelOffset, pixelOffset + pixelCount)
  DeviceAddress nodes;      // LightTreeNode[]
  DeviceAddress cuts;       // CutState[pixelCount], then CutEntry[pixelCount][maxCut]: this range's cuts
  // uint counters[8], then uint lists[2][pixelCount]: the cuts still refined, as lists of the range's
  // pixels (SIMD lanes stay busy while cut sizes vary). Refinement pass i reads list i % 2 (its length
  // counters[i % 3]), appends the cuts it leaves unfinished to the other (counters[(i + 1) % 3]) and
  // zeroes counters[(i + 2) % 3], which no invocation of pass i reads and pass i + 1 appends to;
  // CUT_START appends to list 0 (counters 0-3 zeroed before it). counters[4..7], over the render: the
  // finished cuts' clusters (low, high word), cuts, cuts that reached maxCut.
  DeviceAddress refining;
  DeviceAddress indirect;   // vec4[] per pixel: the cut's estimate (unnormalised flux, as gather_vpls')
  DeviceAddress bound;      // vec4[] per pixel: sum over the cut of max(estimate, bound), >= its error
  DeviceAddress counters;
  DeviceAddress chunks;     // the light set's chunk table (LightSelection.chunks), for the representatives
  uint chunkShift;
  uint pixelOffset;
  uint pixelCount;
  uint mode;                // CUT_*
  uint maxCut;              // stochastic lightcuts: the cut's size
  float cutError;           // relative: a cluster is refined while luminance(bound) > this * estimate
  float clampValue;         // c of min{c, f_r G}; +inf disables clamping
  uint root;                // where every cut starts
  uint rootWithoutCaustics; // ... of a primary hit that leaves caustic lights out (caustics apart)
  uint causticsApart;
  uint pass;                // CUT_REFINE, CUT_SAMPLE: i, from 0
  uint sampleIndex;         // the pixel sample whose hits these are: the stochastic draws' stream
  uint seed;                // ... and their seed
  uint pad;
};
GPU_SIZE(CutPush, 128)

GPU_NAMESPACE_END
#endif
