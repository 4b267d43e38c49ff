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

uint rngNextUint(inout Rng rng) {
  rng.state = rng.state * 747796405u + 2891336453u;
  uint s = rng.state;
  uint word = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
  return (word >> 22u) ^ word;
}

// The top 24 bits of a 32-bit fraction: exactly representable, always < 1.
float unitFloat(uint bits) { return float(bits >> 8u) * (1.0 / 16777216.0); }

float rngNext(inout Rng rng) { return unitFloat(rngNextUint(rng)); }

vec2 rngNext2(inout Rng rng) { return vec2(rngNext(rng), rngNext(rng)); }
#endif
