#version 460
#extension GL_GOOGLE_include_directive : require
// Visibility stage: one hemi-octahedral depth map per selected light (or receiver point), rendered by
// compute, every texel the closest hit along its centre direction from the point into its hemisphere.
//
// A map's rays share their origin, so the map is cut into tiles of SHADOW_TILE_SIDE² texels and each tile
// first lists, once, the triangles its texels' directions can reach: one invocation per tile walks the
// BVH with the cone around those directions (its angle measured: the widest angle between the cone's
// axis and a texel's direction, plus slack for rounding) and keeps the triangles that meet the pyramid
// around that cone. Every texel then tests only its tile's list; the closest hit among a list that holds
// every triangle a ray can reach is the ray's closest hit, so the maps are those of one ray per texel
// (the tests compare them with pc.traverseEveryTexel's). A tile whose cone meets more than
// SHADOW_TILE_LIST triangles (a large scene, a wide cone) traces each of its texels through the BVH.
// On lavapipe (Cornell box, 16k maps of 32²) the lists are about 6 triangles and this is 2x faster than
// a ray per texel: what a ray costs there is its fetches, and a list's triangle is fetched once for
// TEXELS_PER_INVOCATION texels (docs/lavapipe.md).
//
// A workgroup renders a whole map, in rounds of SHADOW_ROUND_TILES tiles: the first invocations list one
// tile each, then the workgroup renders those tiles, SHADOW_TILE_SIDE² / TEXELS_PER_INVOCATION
// invocations a tile (so a subgroup of up to 16 walks one list).
#include "lib/accumulate.glsl"
#include "many_light/light_record.glsl"
#include "many_light/shadow_maps.glsl"

#define SHADOW_TILE_SIDE 8u
#define SHADOW_ROUND_TILES 16u  // tiles a workgroup lists at once (a 32² map is one round)
#define SHADOW_TILE_LIST 64u
#define TEXELS_PER_INVOCATION 4u  // texels of a tile (a column's every other row) one invocation renders
layout(local_size_x = 64) in;  // visibility.h: ShadowMaps::kThreadsPerMap
layout(push_constant, scalar) uniform Push { ShadowMapPush pc; };

shared uint tileLists[SHADOW_ROUND_TILES][SHADOW_TILE_LIST];
shared uint tileListSizes[SHADOW_ROUND_TILES];  // SHADOW_TILE_LIST + 1: too many, its texels traverse the BVH

// Slack on the cone's angle for rounding (radians; directions are exact to about 1e-6).
const float CONE_SLACK = 1e-3;
const float NO_RAY = 2.0;  // a cosine above any: no texel of the tile has a ray (all below the surface)

// The tile's directions lie within a cone (apex, axis, angle); culling uses the square pyramid around
// that cone (four planes through the apex, each tangent to the cone) and the plane through the apex
// across the axis: a box or triangle wholly outside one of those planes holds no point a ray of the tile
// reaches. A cone of 60 degrees or wider (maps of under 16 texels a side) culls nothing.
struct TileFrustum {
  vec3 apex;
  vec3 normals[5];  // outward: a point x is outside plane k when dot(normals[k], x - apex) > 0
  bool culls;
};

TileFrustum tileFrustum(vec3 apex, vec3 axis, float angle) {
  TileFrustum f;
  f.apex = apex;
  f.culls = angle < radians(60.0);
  vec3 u, v;
  basisFromNormal(axis, u, v);
  float c = cos(angle), s = sin(angle);
  f.normals[0] = c * u - s * axis;
  f.normals[1] = -c * u - s * axis;
  f.normals[2] = c * v - s * axis;
  f.normals[3] = -c * v - s * axis;
  f.normals[4] = -axis;
  return f;
}

bool boxMeetsFrustum(TileFrustum f, vec3 lo, vec3 hi) {
  if (!f.culls) return true;
  for (uint k = 0u; k < 5u; ++k) {
    vec3 n = f.normals[k];
    vec3 nearest = mix(hi, lo, greaterThan(n, vec3(0.0)));  // the corner least far along n
    if (dot(n, nearest - f.apex) > 0.0) return false;
  }
  return true;
}

bool triangleMeetsFrustum(TileFrustum f, TriangleGeometry tri) {
  if (!f.culls) return true;
  vec3 a = tri.v0 - f.apex, b = a + tri.edge1, c = a + tri.edge2;
  for (uint k = 0u; k < 5u; ++k) {
    vec3 n = f.normals[k];
    if (dot(n, a) > 0.0 && dot(n, b) > 0.0 && dot(n, c) > 0.0) return false;
  }
  return true;
}

// The tile's list: the triangles of every leaf whose boxes meet the cone, depth first (one invocation).
uint collectTileTriangles(TileFrustum cone, uint slot) {
  uint size = 0u;
  uint stack[BVH_STACK_SIZE];
  uint stackSize = 0u;
  uint reference = 0u;  // the root
  while (true) {
    if ((reference & BVH_LEAF) != 0u) {
      uint first = reference & BVH_LEAF_FIRST_MASK;
      uint end = first + ((reference & ~BVH_LEAF) >> BVH_LEAF_COUNT_SHIFT);
      for (uint i = first; i < end; ++i) {
        countFlops(FLOPS_CONE_TRIANGLE);
        if (!triangleMeetsFrustum(cone, fetchTriangle(i))) continue;
        if (size == SHADOW_TILE_LIST) return SHADOW_TILE_LIST + 1u;
        tileLists[slot][size++] = i;
      }
    } else {
      countFlops(FLOPS_CONE_NODE);
      BvhNode node = fetchNode(reference);
      vec3 lo0, hi0, lo1, hi1;
      decodeChildBoxes(node, lo0, hi0, lo1, hi1);
      bool meets0 = boxMeetsFrustum(cone, lo0, hi0), meets1 = boxMeetsFrustum(cone, lo1, hi1);
      uint child0 = childReference(node, reference, 0u), child1 = childReference(node, reference, 1u);
      if (meets0 || meets1) {
        if (meets0 && meets1) stack[stackSize++] = child1;
        reference = meets0 ? child0 : child1;
        continue;
      }
    }
    if (stackSize == 0u) break;
    reference = stack[--stackSize];
  }
  return size;
}

// The closest of a list's triangles along each of an invocation's directions (INF for none): one fetch
// of a triangle serves all of them (fetches, not arithmetic, are what a triangle test costs on lavapipe),
// and so does the half of Möller–Trumbore that depends on the origin alone.
void closestInTileList(uint slot, vec3 origin, vec3 dirs[TEXELS_PER_INVOCATION],
                       inout float closest[TEXELS_PER_INVOCATION]) {
  uint size = tileListSizes[slot];
  countFlops(size * (FLOPS_LIST_TRIANGLE + TEXELS_PER_INVOCATION * FLOPS_LIST_TEXEL));
  for (uint k = 0u; k < size; ++k) {
    TriangleGeometry tri = fetchTriangle(tileLists[slot][k]);
    vec3 s = origin - tri.v0;
    vec3 q = cross(s, tri.edge1);
    float tq = dot(tri.edge2, q);
    for (uint i = 0u; i < TEXELS_PER_INVOCATION; ++i) {
      vec3 p = cross(dirs[i], tri.edge2);
      float invDet = 1.0 / dot(tri.edge1, p);  // 0 gives inf/NaN, which every comparison below rejects
      float u = dot(s, p) * invDet, v = dot(dirs[i], q) * invDet, t = tq * invDet;
      if (u >= 0.0 && u <= 1.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < closest[i]) closest[i] = t;
    }
  }
}

vec3 texelDirection(uvec2 texel, vec3 t, vec3 b, vec3 n) {
  vec2 e = (vec2(texel) + 0.5) / float(pc.mapSize) * 2.0 - 1.0;
  vec3 local = hemiOctDecode(e);
  return local.x * t + local.y * b + local.z * n;
}

struct MapFrame {
  vec3 origin;  // where the map's rays start
  vec3 t, b, n;
  vec3 geometricNormal;
};

// A direction under the geometric surface (shading normals tilt) sees the surface itself: depth 0.
bool isAbove(MapFrame f, vec3 dir) { return dot(dir, f.geometricNormal) > 0.0; }

// Lists tile `tile` of the map into slot `slot`: the cone from the tile's corners' mean direction that
// holds every one of its texels' directions above the surface.
uint listTile(MapFrame f, uint tilesPerSide, uint tile, uint slot) {
  uvec2 first = uvec2(tile % tilesPerSide, tile / tilesPerSide) * SHADOW_TILE_SIDE;
  uvec2 last = min(first + SHADOW_TILE_SIDE, uvec2(pc.mapSize)) - 1u;
  vec3 axis = normalize(texelDirection(first, f.t, f.b, f.n) + texelDirection(last, f.t, f.b, f.n) +
                        texelDirection(uvec2(first.x, last.y), f.t, f.b, f.n) +
                        texelDirection(uvec2(last.x, first.y), f.t, f.b, f.n));
  float widest = NO_RAY;
  for (uint y = first.y; y <= last.y; ++y)
    for (uint x = first.x; x <= last.x; ++x) {
      vec3 dir = texelDirection(uvec2(x, y), f.t, f.b, f.n);
      if (isAbove(f, dir)) widest = min(widest, dot(axis, dir));
    }
  if (widest == NO_RAY) return 0u;
  return collectTileTriangles(tileFrustum(f.origin, axis, acos(clamp(widest, -1.0, 1.0)) + CONE_SLACK), slot);
}

void main() {
  uint entry = gl_WorkGroupID.x;  // one workgroup a map
  uint lane = gl_LocalInvocationIndex;
  SceneData scene = SceneRef(pc.scene).data;
  LightSelection lights = pc.lights;
  uint selected = lights.entryOffset + entry;
  SurfaceRecord s;  // (if/else, not ?: with a buffer's struct: see selectedEntry)
  if (pc.points != 0ul)
    s = PrimaryHits(pc.points).v[Uints(pc.pointIndices).v[selected]].surface;
  else
    s = loadLight(lights, selectedEntry(lights, selected).light).surface;
  MapFrame f;
  shadowFrame(s.normal, f.t, f.b);
  f.n = s.normal;
  f.geometricNormal = s.geometricNormal;
  f.origin = vplRayOrigin(scene, s);

  uint tilesPerSide = (pc.mapSize + SHADOW_TILE_SIDE - 1u) / SHADOW_TILE_SIDE;
  uint tiles = tilesPerSide * tilesPerSide;
  Floats depths = Floats(pc.depths + 4ul * uint64_t(entry) * pc.mapSize * pc.mapSize);
  SampleCounts counts = noCounts();
  // Rounds of SHADOW_ROUND_TILES tiles: the first invocations list one tile each, then the whole
  // workgroup renders the round's tiles, 64 / invocationsPerTile of them at a time.
  for (uint round = 0u; round < tiles; round += SHADOW_ROUND_TILES) {
    uint roundTiles = min(SHADOW_ROUND_TILES, tiles - round);
    if (lane < roundTiles)
      tileListSizes[lane] = pc.traverseEveryTexel != 0u ? SHADOW_TILE_LIST + 1u : listTile(f, tilesPerSide, round + lane, lane);
    barrier();
    // SHADOW_TILE_SIDE² / TEXELS_PER_INVOCATION invocations a tile (a subgroup of 8 within one tile, so
    // its list walk is uniform there), each rendering TEXELS_PER_INVOCATION texels rowStep rows apart.
    const uint invocationsPerTile = SHADOW_TILE_SIDE * SHADOW_TILE_SIDE / TEXELS_PER_INVOCATION;
    const uint rowStep = SHADOW_TILE_SIDE / TEXELS_PER_INVOCATION;
    for (uint group = 0u; group < roundTiles; group += 64u / invocationsPerTile) {
      uint slot = group + lane / invocationsPerTile;
      uint tile = round + slot;
      uint inTile = lane % invocationsPerTile;
      uvec2 first = uvec2(tile % tilesPerSide, tile / tilesPerSide) * SHADOW_TILE_SIDE +
                    uvec2(inTile % SHADOW_TILE_SIDE, inTile / SHADOW_TILE_SIDE);
      vec3 dirs[TEXELS_PER_INVOCATION];
      float closest[TEXELS_PER_INVOCATION];
      for (uint i = 0u; i < TEXELS_PER_INVOCATION; ++i) {
        dirs[i] = texelDirection(min(first + uvec2(0u, i * rowStep), uvec2(pc.mapSize - 1u)), f.t, f.b, f.n);
        closest[i] = INF;
      }
      if (slot >= roundTiles) continue;
      bool listed = tileListSizes[slot] <= SHADOW_TILE_LIST;
      if (listed) closestInTileList(slot, f.origin, dirs, closest);
      for (uint i = 0u; i < TEXELS_PER_INVOCATION; ++i) {
        uvec2 texel = first + uvec2(0u, i * rowStep);
        if (!all(lessThan(texel, uvec2(pc.mapSize)))) continue;
        counts.rays++;
        bool above = isAbove(f, dirs[i]);
        Hit hit;
        if (!listed && above && closestHit(scene, f.origin, dirs[i], INF, hit)) closest[i] = hit.t;
        depths.v[texel.y * pc.mapSize + texel.x] = !above ? 0.0 : closest[i] == INF ? NO_OCCLUDER : closest[i];
      }
    }
    barrier();
  }
  flushCounts(pc.counters, counts);
}
