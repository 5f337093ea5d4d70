#include <math.h>

#include "constants.h"
#include "noise.h"

uint64_t noiseMix(uint64_t z) {
    z = (z ^ (z >> 30)) * (uint64_t)NOISE_MIX_1;
    z = (z ^ (z >> 27)) * (uint64_t)NOISE_MIX_2;
    return z ^ (z >> 31);
}

/* the stream's key: the seed mixed, offset by the stream, mixed again; then the counter-th
   SplitMix64 output from that key */
uint64_t noiseWord(uint64_t seed, uint64_t stream, uint64_t counter) {
    const uint64_t key = noiseMix(noiseMix(seed) + stream);
    return noiseMix(key + (uint64_t)NOISE_GOLDEN * (counter + 1u));
}

double noiseUniform(uint64_t seed, uint64_t stream, uint64_t counter) {
    /* 52 bits + 1/2: exact in a double, never 0 or 1 (log(u) below stays finite) */
    return ((double)(noiseWord(seed, stream, counter) >> 12) + 0.5) * 0x1p-52;
}

void fixNoise(uint64_t seed, uint64_t q, double n[3]) {
    const uint64_t first = (uint64_t)UNIFORMS_PER_FIX * q;
    const double u1 = noiseUniform(seed, NOISE_STREAM, first);
    const double u2 = noiseUniform(seed, NOISE_STREAM, first + 1u);
    const double u3 = noiseUniform(seed, NOISE_STREAM, first + 2u);
    const double u4 = noiseUniform(seed, NOISE_STREAM, first + 3u);
    const double r1 = sqrt(-2.0 * log(u1));
    const double r2 = sqrt(-2.0 * log(u3));
    n[0] = r1 * cos(TWO_PI * u2);
    n[1] = r1 * sin(TWO_PI * u2);
    n[2] = r2 * cos(TWO_PI * u4);
}

int fixKept(uint64_t seed, uint64_t q, double dropout) {
    return q == 0 || noiseUniform(seed, DROPOUT_STREAM, q) >= dropout;
}
