/*
 * sampler.h — the random numbers of one pixel sample (internal).
 *
 * Determinism is the point: the numbers a sample draws depend on the
 * pixel's absolute coordinates in the full image, the sample's index and
 * the render's seed only, never on the thread, the tile or the
 * sub-rectangle that happens to render it. So a border render, a tile of a
 * farm job and a full render give the same pixel bit for bit.
 *
 * Each (pixel, sample, seed) starts its own PCG32 stream (O'Neill, "PCG: A
 * Family of Simple Fast Space-Efficient Statistically Good Algorithms for
 * Random Number Generation", 2014: the 64-bit LCG with the XSH RR output),
 * its state and stream chosen by hashing the triple with SplitMix64
 * (Steele, Lea, Flood, "Fast Splittable Pseudorandom Number Generators",
 * OOPSLA 2014), so that neighbouring pixels and consecutive samples get
 * unrelated streams. Independent uniform numbers keep the per-pixel
 * variance estimate honest (a low-discrepancy sequence would make the
 * sample variance overstate the error).
 */
#ifndef SUNLIT_RENDER_SAMPLER_H
#define SUNLIT_RENDER_SAMPLER_H

#include <stdint.h>

typedef struct sunlit__sampler {
    uint64_t state;
    uint64_t increment; /* odd: selects the stream */
} sunlit__sampler;

/* SplitMix64's finaliser: a bijective 64-bit mix. */
static inline uint64_t sunlit__mix64(uint64_t z)
{
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline uint32_t sunlit__sampler_next_u32(sunlit__sampler *s)
{
    uint64_t old = s->state;
    s->state = old * 6364136223846793005ull + s->increment;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31u));
}

/* The stream of sample `sample_index` of pixel (x, y) of the full image. */
static inline void sunlit__sampler_start(sunlit__sampler *s, uint32_t x, uint32_t y,
                                         uint32_t sample_index, uint64_t seed)
{
    uint64_t key = sunlit__mix64(seed ^ sunlit__mix64(((uint64_t)y << 32) | x));
    uint64_t stream = sunlit__mix64(key ^ sunlit__mix64((uint64_t)sample_index + 1u));
    s->state = 0;
    s->increment = (stream << 1u) | 1u;
    sunlit__sampler_next_u32(s);
    s->state += sunlit__mix64(stream ^ 0xD1B54A32D192ED03ull);
    sunlit__sampler_next_u32(s);
}

/* A uniform float in [0, 1): the top 24 bits, so 1 is never returned. */
static inline float sunlit__sampler_next(sunlit__sampler *s)
{
    return (float)(sunlit__sampler_next_u32(s) >> 8) * 0x1p-24f;
}

#endif
