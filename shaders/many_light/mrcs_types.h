// Matrix row-column sampling (Hasan, Pellacini & Bala 2007): the row pass's push constants and the
// layout of the reduced columns it writes.
#ifndef MANYLIGHT_MRCS_TYPES_H
#define MANYLIGHT_MRCS_TYPES_H

#include "lib/shared_prelude.h"
#include "many_light/vpl_types.h"

GPU_NAMESPACE_BEGIN

// The reduced column of light j is rho_j: its clamped contribution (RGB) at each of the R row points,
// 3R numbers. The clustering needs only |rho_j| and the directions rho_j / |rho_j|, compared through a
// random projection to MRCS_PROJECTION_DIMS dimensions (Johnson-Lindenstrauss; the paper projects too),
// so a column is stored as MRCS_COLUMN_FLOATS floats: |rho_j|^2, then P rho_j. 36 bytes a light. P's
// entries are +-1/sqrt(dims), their signs hashed from the row and projectionSeed (a Rademacher matrix,
// as good for Johnson-Lindenstrauss as a Gaussian one: Achlioptas 2003): gather_rows computes them,
// where reading a Gaussian matrix from a buffer, 24 words a pair lane by lane, took 40 % of the pass.
GPU_CONST MRCS_PROJECTION_DIMS = 8u;
GPU_CONST MRCS_COLUMN_FLOATS = 9u;

// gather_rows.comp: for each selected light (a contiguous range), its contributions at rows
// [rowOffset, rowOffset + rowCount), added into its reduced column. Visibility: a shadow ray, or the
// paper's way, a depth map at each row point (the hemisphere around its normal) looked up toward the light.
struct RowsPush {
  DeviceAddress scene;
  DeviceAddress hits;        // PrimaryHit[] of the image, by pixel
  DeviceAddress rowPixels;   // uint[]: the pixel of each row
  DeviceAddress columns;     // float[light][MRCS_COLUMN_FLOATS], by the light's index in the set
  DeviceAddress counters;
  LightSelection lights;
  uint rowOffset;
  uint rowCount;
  float clampValue;          // c of min{c, f_r G}: the matrix is of the clamped contributions
  uint diffuseEmission;      // 1: lights emit through their diffuse lobe only
  DeviceAddress rowMaps;     // 0: a shadow ray per (row, light); else the rows' shadow maps from
                             // rowMapBase on (render_shadow_maps at the row points)
  uint rowMapBase;
  uint mapSize;
  uint seed;                 // of the VSL integrals' directions (the columns' gather uses the same)
  uint projectionSeed;       // of P's signs (from the choice seed)
  uint causticsApart;        // GatherPush's: the columns' gather leaves the same pairs out
  float nearRadius;          // GatherPush's: the same near pairs left out
};
GPU_SIZE(RowsPush, 120)

// gather_near.comp: row-column sampling's near field (near_field.h). The host lists the (pixel, light)
// pairs closer than nearRadius; each that is a near pair (light_pair.glsl's isNearPair) adds its clamped
// contribution, seen through a shadow ray, to its pixel: exactly what the brute-force gather adds for it.
struct NearCandidate {
  uint pixel;
  uint light;  // index in the light set
};
GPU_SIZE(NearCandidate, 8)

struct NearPush {
  DeviceAddress scene;
  DeviceAddress hits;        // PrimaryHit[] of the image, by pixel
  DeviceAddress candidates;  // NearCandidate[]
  DeviceAddress indirect;    // vec4[] per pixel (float atomics: a pixel has many candidates)
  DeviceAddress removed;     // vec4[] per pixel: what clamping took away
  DeviceAddress counters;
  LightSelection lights;     // the whole light set (its chunks)
  uint candidateOffset;
  uint candidateCount;
  float clampValue;
  float nearRadius;
  uint diffuseEmission;      // 1: lights emit through their diffuse lobe only
  uint seed;                 // of the VSL integrals' directions (the gathers' own)
  uint causticsApart;        // GatherPush's
  uint pad;
};
GPU_SIZE(NearPush, 112)

GPU_NAMESPACE_END
#endif
