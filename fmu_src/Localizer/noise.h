#ifndef NOISE_H
#define NOISE_H

/* The Localizer's counter-based random numbers (docs/plant-fmus.md, "The noise generator"):
   every number is a pure function of (seed, stream, counter), so fix q's noise and dropout
   depend on (seed, q) only, never on how often or in which order the FMU is evaluated.
   plant/noise.py is the Python twin. */

#include <stdint.h>

#define NOISE_GOLDEN 0x9E3779B97F4A7C15u    /* 2^64 / golden ratio: SplitMix64's increment */
#define NOISE_MIX_1 0xBF58476D1CE4E5B9u     /* SplitMix64's finalizer multipliers */
#define NOISE_MIX_2 0x94D049BB133111EBu
#define NOISE_STREAM 1                      /* the stream of the fixes' Gaussian noise */
#define DROPOUT_STREAM 2                    /* the stream of the fixes' dropouts */
#define UNIFORMS_PER_FIX 4                  /* two Box-Muller pairs, the last normal unused */

/* SplitMix64's finalizer: a bijective 64-bit mix */
uint64_t noiseMix(uint64_t z);
/* the 64-bit word counter of stream of seed */
uint64_t noiseWord(uint64_t seed, uint64_t stream, uint64_t counter);
/* that word as a uniform double in (0, 1): ((word >> 12) + 0.5) 2^-52 */
double noiseUniform(uint64_t seed, uint64_t stream, uint64_t counter);
/* fix q's three standard normals (Box-Muller) */
void fixNoise(uint64_t seed, uint64_t q, double n[3]);
/* whether fix q is kept (q = 0 always; else its dropout uniform >= dropout) */
int fixKept(uint64_t seed, uint64_t q, double dropout);

#endif /* NOISE_H */
