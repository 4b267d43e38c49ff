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

// The generator as `steps` draws would leave it, in log2(steps) steps (Brown's jump-ahead for the LCG
// under rngNextUint: state -> a state + c, composed by squaring).
void rngAdvance(inout Rng rng, uint steps) {
  uint multiplier = 747796405u, increment = 2891336453u;
  uint totalMultiplier = 1u, totalIncrement = 0u;
  while (steps > 0u) {
    if ((steps & 1u) != 0u) {
      totalMultiplier *= multiplier;
      totalIncrement = totalIncrement * multiplier + increment;
    }
    increment *= multiplier + 1u;
    multiplier *= multiplier;
    steps >>= 1u;
  }
  rng.state = totalMultiplier * rng.state + totalIncrement;
}

vec2 rngNext2(inout Rng rng) { return vec2(rngNext(rng), rngNext(rng)); }

// Randomized quasi-Monte Carlo: 2D points of the Sobol' sequence (its first two dimensions, a (0,2)-sequence:
// every aligned block of 2^m consecutive points puts one point in each of 2^m equal boxes of any shape
// 2^a x 2^b), Owen-scrambled by hashing as Burley ("Practical hash-based Owen scrambling", JCGT 2020)
// describes it. Each scrambled point alone is uniform, so estimates stay unbiased; a pixel's first N
// samples of one pair of dimensions are stratified as a whole. Distinct `seed`s give independent
// scrambles and, by a nested scramble of the index, decorrelated orders, so pairs of dimensions drawn
// with different seeds do not line up with each other.

// Owen scrambling of the bits of x, most significant first: each bit flips by a hash of the bits above
// it. The Laine-Karras multiply-xor hash carries information from low to high bits only, so it runs on
// the reversed word.
uint nestedUniformScramble(uint x, uint seed) {
  x = bitfieldReverse(x);
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return bitfieldReverse(x);
}

// The Sobol' sequence's second dimension: its generator matrix is Pascal's triangle mod 2, whose columns
// are the direction words 0x80000000, 0xc0000000, 0xa0000000, 0xf0000000, ... (v ^= v >> 1).
uint sobolSecondDimension(uint index) {
  uint result = 0u;
  for (uint v = 0x80000000u; index != 0u; index >>= 1u, v ^= v >> 1u)
    if ((index & 1u) != 0u) result ^= v;
  return result;
}

vec2 scrambledSobol2(uint index, uint seed) {
  uint i = nestedUniformScramble(index, pcgHash(seed));  // shuffles the order, aligned blocks kept
  uvec2 p = uvec2(bitfieldReverse(i), sobolSecondDimension(i));
  return vec2(unitFloat(nestedUniformScramble(p.x, pcgHash(seed ^ 0x5bd1e995u))),
              unitFloat(nestedUniformScramble(p.y, pcgHash(seed ^ 0x1b873593u))));
}
#endif
