// Deterministic per-pixel random numbers: a PCG hash seeds a PCG stream from (pixel, sample, seed),
// so a render is reproducible for a given --seed whatever the dispatch split.
#ifndef RANDOM_GLSL
#define RANDOM_GLSL

uint pcgHash(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

struct Rng { uint state; };

Rng rngCreate(uint stream, uint sampleIndex, uint seed) {
  return Rng(pcgHash(stream ^ pcgHash(sampleIndex ^ pcgHash(seed + 0x9e3779b9u))));
}

float rngNext(inout Rng rng) {
  rng.state = rng.state * 747796405u + 2891336453u;
  uint s = rng.state;
  uint word = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
  word = (word >> 22u) ^ word;
  return float(word >> 8u) * (1.0 / 16777216.0);  // 24 bits: exactly representable, always < 1
}

vec2 rngNext2(inout Rng rng) { return vec2(rngNext(rng), rngNext(rng)); }
#endif
