#version 460
#extension GL_GOOGLE_include_directive : require
// Lightcuts (Walter, Fernandez, Arbree, Bala, Donikian & Greenberg 2005): each receiver x sums, over a
// cut of the light tree, every cluster's estimate (weight_C / weight_rep) * Phi_rep f_rep min{c, f_x G} V
// of its representative rep (the contribution gather_vpls would add for that light), refining the
// cluster of the largest error bound (light_cuts.glsl) into its children until every cluster's bound is
// at most cutError times the cut's estimate (luminance), or the cut has maxCut clusters. The cut lives
// in a buffer between dispatches (the loop budget: CUT_REFINE_STEPS); a child that keeps its parent's
// representative keeps its evaluation too, so each refinement costs one shadow ray.
//
// Stochastic lightcuts (Yuksel 2019, STOCHASTIC_CUTS): the cut of maxCut clusters is chosen by the bounds
// alone (no shadow ray), then each cluster draws one of its lights by walking down the tree, at each
// node toward a child with probability in proportion to its bound (a tenth by weight: every light of
// the cluster keeps a chance), and adds that light's contribution over the walk's probability: an
// unbiased estimate of the sum over every light.
#include "lib/accumulate.glsl"
#include "lib/random.glsl"
#include "many_light/light_cuts.glsl"

layout(local_size_x = 64) in;
layout(push_constant, scalar) uniform Push { CutPush pc; };
layout(constant_id = SPEC_VPL_EMISSION_DIFFUSE) const bool VPL_EMISSION_DIFFUSE = false;
layout(constant_id = SPEC_STOCHASTIC_CUTS) const bool STOCHASTIC_CUTS = false;

layout(buffer_reference, scalar) buffer CutStates { CutState v[]; };
layout(buffer_reference, scalar) buffer CutEntries { CutEntry v[]; };

CutStates states() { return CutStates(pc.cuts); }
// The cut of pixel `local` of this range: maxCut entries.
CutEntries entriesOf(uint local) {
  return CutEntries(pc.cuts + uint64_t(pc.pixelCount) * 32ul + uint64_t(local) * uint64_t(pc.maxCut) * 28ul);
}

const uint REFINING_COUNTERS = 8u;
uint activeCount(uint list) { return Uints(pc.refining).v[list]; }
uint activePixel(uint list, uint i) { return Uints(pc.refining).v[REFINING_COUNTERS + list * pc.pixelCount + i]; }
void appendActive(uint list, uint counter, uint local) {
  uint slot = atomicAdd(Uints(pc.refining).v[counter], 1u);
  Uints(pc.refining).v[REFINING_COUNTERS + list * pc.pixelCount + slot] = local;
}

// A finished cut into the render's counts (gpu::CutPush::refining).
void countCut(CutState state) {
  if (state.size == 0u) return;
  Uints stats = Uints(pc.refining);
  uint before = atomicAdd(stats.v[4], state.size);
  if (before + state.size < before) atomicAdd(stats.v[5], 1u);  // the low word wrapped
  atomicAdd(stats.v[6], 1u);
  if (state.done == 2u) atomicAdd(stats.v[7], 1u);
}

float key(CutEntry e) { return luminance(e.bound); }

LightSelection lightSet() { return LightSelection(pc.chunks, 0ul, 0u, 0u, 0u, pc.chunkShift); }

// A light's clamped contribution (gather_vpls'), visibility included, over `scale`.
vec3 lightContribution(SceneData scene, uint light, PrimaryHit x, VplReceiver receiver, float scale, inout SampleCounts counts) {
  Vpl vpl = loadLight(lightSet(), light);
  LightPair pair = lightPair(scene, vpl, x, receiver, LightModel(VPL_EMISSION_DIFFUSE, false, 1u), 0u);
  if (!pair.valid || !(scale > 0.0)) return vec3(0.0);
  counts.rays++;
  if (rayVisibility(scene, vpl.surface, x.surface) <= 0.0) return vec3(0.0);
  vec3 value = pair.full * min(1.0, pc.clampValue / pair.receiverPeak) / scale;
  if (!isFinite(value)) {
    counts.nonFinite++;
    return vec3(0.0);
  }
  return value;
}

// The representative's contribution per unit of its weight.
vec3 representativeUnit(SceneData scene, uint light, PrimaryHit x, VplReceiver receiver, inout SampleCounts counts) {
  Vpl vpl = loadLight(lightSet(), light);
  return lightContribution(scene, light, x, receiver, vpl.flux.x + vpl.flux.y + vpl.flux.z, counts);
}

CutEntry clusterEntry(SceneData scene, uint node, vec3 unit, PrimaryHit x, ReceiverBound rb) {
  LightTreeNode n = LightTreeNodes(pc.nodes).v[node];
  vec3 bound = n.left == LIGHT_TREE_LEAF ? vec3(0.0) : clusterBound(n, x, rb, pc.clampValue);
  return CutEntry(node, unit, bound);
}

float nodeWeight(uint node) { return LightTreeNodes(pc.nodes).v[node].weight; }

// The max-heap on key(): entry 0 moved down to its place, or the last entry up to its place.
void siftDown(CutEntries heap, uint size) {
  uint i = 0u;
  CutEntry moving = heap.v[0];
  for (;;) {
    uint child = 2u * i + 1u;
    if (child >= size) break;
    if (child + 1u < size && key(heap.v[child + 1u]) > key(heap.v[child])) child++;
    if (key(heap.v[child]) <= key(moving)) break;
    heap.v[i] = heap.v[child];
    i = child;
  }
  heap.v[i] = moving;
}

void siftUp(CutEntries heap, uint last) {
  uint i = last;
  CutEntry moving = heap.v[last];
  while (i > 0u) {
    uint parent = (i - 1u) / 2u;
    if (key(heap.v[parent]) >= key(moving)) break;
    heap.v[i] = heap.v[parent];
    i = parent;
  }
  heap.v[i] = moving;
}

uint rootFor(PrimaryHit x) {
  bool withoutCaustics = pc.causticsApart != 0u && leavesCausticsOut(x);
  return withoutCaustics ? pc.rootWithoutCaustics : pc.root;
}

// Stochastic lightcuts' cut: the cluster of the largest bound split until the cut has maxCut clusters
// or no cluster's bound is above 0 but a single light's.
void chooseCut(SceneData scene, uint local, uint root, PrimaryHit x, VplReceiver receiver) {
  CutEntries heap = entriesOf(local);
  ReceiverBound rb = receiverBound(receiver, x);
  heap.v[0] = clusterEntry(scene, root, vec3(0.0), x, rb);
  uint size = 1u;
  while (size < pc.maxCut) {
    CutEntry top = heap.v[0];
    LightTreeNode node = LightTreeNodes(pc.nodes).v[top.node];
    if (!(key(top) > 0.0) || node.left == LIGHT_TREE_LEAF) break;
    heap.v[0] = clusterEntry(scene, node.left, vec3(0.0), x, rb);
    siftDown(heap, size);
    heap.v[size] = clusterEntry(scene, node.right, vec3(0.0), x, rb);
    siftUp(heap, size);
    size++;
  }
  CutState state = CutState(vec3(0.0), size, 1u, 0u, 0u, 0u);
  states().v[local] = state;
  countCut(state);
}

void startCut(SceneData scene, uint local, PrimaryHit x, VplReceiver receiver, inout SampleCounts counts) {
  CutState state = CutState(vec3(0.0), 0u, 1u, 0u, 0u, 0u);
  uint root = x.valid == HIT_NONE ? LIGHT_TREE_LEAF : rootFor(x);
  if (STOCHASTIC_CUTS && root != LIGHT_TREE_LEAF) {
    chooseCut(scene, local, root, x, receiver);
    return;
  }
  if (root != LIGHT_TREE_LEAF) {
    uint light = LightTreeNodes(pc.nodes).v[root].representative;
    CutEntry e = clusterEntry(scene, root, representativeUnit(scene, light, x, receiver, counts), x, receiverBound(receiver, x));
    entriesOf(local).v[0] = e;
    state = CutState(nodeWeight(root) * e.unit, 1u, 0u, 0u, 0u, 0u);
    appendActive(0u, 0u, local);
  }
  states().v[local] = state;
}

// Up to CUT_REFINE_STEPS refinements of the cluster whose bound is the largest.
void refineCut(SceneData scene, uint local, CutState state, PrimaryHit x, VplReceiver receiver, inout SampleCounts counts) {
  CutEntries heap = entriesOf(local);
  ReceiverBound rb = receiverBound(receiver, x);
  for (uint step = 0u; step < CUT_REFINE_STEPS; ++step) {
    CutEntry top = heap.v[0];
    if (key(top) <= pc.cutError * luminance(state.estimate)) {
      state.done = 1u;
      break;
    }
    LightTreeNode node = LightTreeNodes(pc.nodes).v[top.node];
    if (node.left == LIGHT_TREE_LEAF || state.size >= pc.maxCut) {  // a leaf's bound is 0: never here
      state.done = 2u;
      break;
    }
    uint children[2] = uint[2](node.left, node.right);
    CutEntry split[2];
    for (uint c = 0u; c < 2u; ++c) {
      uint light = LightTreeNodes(pc.nodes).v[children[c]].representative;
      vec3 unit = light == node.representative ? top.unit : representativeUnit(scene, light, x, receiver, counts);
      split[c] = clusterEntry(scene, children[c], unit, x, rb);
    }
    state.estimate += nodeWeight(node.left) * split[0].unit + nodeWeight(node.right) * split[1].unit -
                      node.weight * top.unit;
    heap.v[0] = split[0];
    siftDown(heap, state.size);
    heap.v[state.size] = split[1];
    siftUp(heap, state.size);
    state.size++;
  }
  states().v[local] = state;
  if (state.done == 0u) appendActive((pc.pass + 1u) % 2u, (pc.pass + 1u) % 3u, local);
}

// The cut's estimate, summed again from its clusters (not the running sum), into the image, and the sum
// of max(estimate, bound) over its clusters into the bound layer: both a cluster's estimate and its true
// sum lie in [0, that], so the pixel's error is at most the layer.
void finishCut(uint local, uint pixel, PrimaryHit x) {
  CutState state = states().v[local];
  CutEntries heap = entriesOf(local);
  vec3 sum = vec3(0.0), bound = vec3(0.0);
  for (uint i = 0u; i < state.size; ++i) {
    CutEntry e = heap.v[i];
    vec3 estimate = nodeWeight(e.node) * e.unit;
    sum += estimate;
    bound += max(estimate, e.bound);
  }
  if (x.valid != HIT_NONE) {
    Vec4s(pc.indirect).v[pixel] += vec4(sum * x.weight, 0.0);
    Vec4s(pc.bound).v[pixel] += vec4(bound * x.weight, 0.0);
  }
  countCut(state);
}

// What a walk down the tree weighs a child by: its bound (its luminance), made finite (a box that holds
// the receiver bounds nothing), with a tenth of the choice by weight, so that no light of a cluster
// whose bound is not 0 goes unchosen.
float childProbability(LightTreeNode a, LightTreeNode b, vec3 boundA, vec3 boundB) {
  float ia = min(luminance(boundA), 3.0e38), ib = min(luminance(boundB), 3.0e38);
  float byBound = ia + ib > 0.0 ? ia / (ia + ib) : 0.5;
  float byWeight = a.weight / (a.weight + b.weight);
  return 0.9 * byBound + 0.1 * byWeight;
}

// Clusters [pass * CUT_SAMPLE_STEPS, ...) of the pixel's stochastic cut: one light each, drawn by a walk
// from the cluster's node, its contribution over the walk's probability into the image.
void sampleCut(SceneData scene, uint local, uint pixel, PrimaryHit x, VplReceiver receiver, inout SampleCounts counts) {
  CutState state = states().v[local];
  CutEntries heap = entriesOf(local);
  ReceiverBound rb = receiverBound(receiver, x);
  uint first = pc.pass * CUT_SAMPLE_STEPS;
  vec3 sum = vec3(0.0);
  for (uint i = first; i < min(first + CUT_SAMPLE_STEPS, state.size); ++i) {
    CutEntry e = heap.v[i];
    if (!(key(e) > 0.0) && LightTreeNodes(pc.nodes).v[e.node].left != LIGHT_TREE_LEAF) continue;  // bound 0: no light
    // Keyed by the cluster, not its place in the heap, which rounding may reorder (the scene moved).
    Rng rng = rngCreate(pixelStreamKey(scene.camera, pixel), pcgHash(pc.sampleIndex) ^ e.node, pc.seed);
    uint n = e.node;
    float probability = 1.0;
    LightTreeNode node = LightTreeNodes(pc.nodes).v[n];
    while (node.left != LIGHT_TREE_LEAF) {
      LightTreeNode a = LightTreeNodes(pc.nodes).v[node.left], b = LightTreeNodes(pc.nodes).v[node.right];
      float pLeft = childProbability(a, b, clusterBound(a, x, rb, pc.clampValue), clusterBound(b, x, rb, pc.clampValue));
      bool left = rngNext(rng) < pLeft;
      probability *= left ? pLeft : 1.0 - pLeft;
      n = left ? node.left : node.right;
      node = left ? a : b;
    }
    sum += lightContribution(scene, node.representative, x, receiver, probability, counts);
  }
  Vec4s(pc.indirect).v[pixel] += vec4(sum * x.weight, 0.0);
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  SceneData scene = SceneRef(pc.scene).data;
  SampleCounts counts = noCounts();
  bool inRange = local < pc.pixelCount;
  if (pc.mode == CUT_REFINE) {
    // Invocation i refines the i-th cut of the pass's list: the cuts still refined fill whole subgroups.
    if (gl_GlobalInvocationID.x == 0u) Uints(pc.refining).v[(pc.pass + 2u) % 3u] = 0u;
    inRange = local < activeCount(pc.pass % 3u);
    if (inRange) local = activePixel(pc.pass % 2u, local);
  }
  if (inRange) {
    uint pixel = pc.pixelOffset + local;
    PrimaryHit x = PrimaryHits(pc.hits).v[pixel];
    VplReceiver receiver;
    if (x.valid != HIT_NONE) receiver = vplReceiver(scene, x);
    if (pc.mode == CUT_START) startCut(scene, local, x, receiver, counts);
    else if (pc.mode == CUT_REFINE) refineCut(scene, local, states().v[local], x, receiver, counts);
    else if (pc.mode == CUT_SAMPLE) { if (x.valid != HIT_NONE) sampleCut(scene, local, pixel, x, receiver, counts); }
    else finishCut(local, pixel, x);
  }
  flushCounts(pc.counters, counts);
}
