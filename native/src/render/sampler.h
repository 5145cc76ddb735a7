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
 *
 * The Sobol sampler (SUNLIT_SAMPLER_SOBOL) draws instead from the 2D Sobol
 * (0,2)-sequence: dimension 0 is van der Corput's radical inverse in base
 * 2, dimension 1 Sobol's second (the Pascal matrix mod 2). Numbers are
 * taken by a dimension counter, two dimensions to a pair; every pair is a
 * "padded" copy of the same 2D sequence with its own seeds per (pixel,
 * pair) (Kollig, Keller, "Efficient Multidimensional Sampling", EG 2002;
 * pbrt-v4's PaddedSobolSampler):
 *   - the sample index is shuffled per (pixel, pair) by a nested uniform
 *     scramble of its bits, so the pairs are decorrelated from each other
 *     and the first 2^k samples are still one aligned block of 2^k points;
 *   - each coordinate is Owen-scrambled with a hash: Burley, "Practical
 *     Hash-based Owen Scrambling", JCGT 9(4), 2020 - the Laine-Karras
 *     permutation (Laine, Karras, "Stratified Sampling for Stochastic
 *     Transparency", EGSR 2011) applied to the reversed bits, in which bit
 *     j is flipped by a hash of the bits above it: a nested uniform (Owen,
 *     1995) scramble, which keeps the (0,2)-sequence's nets (the first 2^k
 *     points of a pixel's pair put exactly one point in each elementary
 *     interval of area 2^-k) and makes every point uniform on [0,1)^2.
 * The integrator sets the counter at fixed places per bounce
 * (sunlit__sampler_set_dimension), so a dimension means the same draw in
 * every sample of a pixel. Everything depends on (pixel, sample, seed,
 * dimension) only, as for the independent sampler.
 *
 * Replicates: the samples of a pixel are two independently scrambled
 * copies of the sequence, interleaved (sample s is point s / 2 of replicate
 * s mod 2, whose key - and so every scramble and index shuffle - is its
 * own). The sample variance of one scrambled sequence overstates its
 * mean's error (the error falls faster than 1 / sqrt(N)); the spread of
 * independent replicates' means does not: randomised quasi-Monte Carlo's
 * error estimate (Owen, "Scrambled Net Variance for Integrals of Smooth
 * Functions", Annals of Statistics 25(4), 1997; L'Ecuyer, Lemieux, "Recent
 * Advances in Randomized Quasi-Monte Carlo Methods", 2002, section 2).
 * Each replicate keeps the nets (its first 2^k points, samples r, r + 2,
 * ..., fill every elementary interval); two is the fewest that give an
 * estimate, and the one that costs the least of Sobol's gain
 * (docs/rendering.md, "Sampler").
 */
#ifndef SUNLIT_RENDER_SAMPLER_H
#define SUNLIT_RENDER_SAMPLER_H

#include <stdint.h>

/* The kinds, sunlit_sampler's values. */
enum { SUNLIT__SAMPLER_INDEPENDENT = 0, SUNLIT__SAMPLER_SOBOL = 1 };

typedef struct sunlit__sampler {
    uint64_t state;
    uint64_t increment; /* odd: selects the stream */
    /* Sobol only: the (pixel, seed) key, the sample index, the next
     * dimension. */
    uint64_t key;
    uint32_t index;
    uint32_t dimension;
    int kind;
} sunlit__sampler;

/* SplitMix64's finaliser: a bijective 64-bit mix. */
static inline uint64_t sunlit__mix64(uint64_t z)
{
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline uint32_t sunlit__pcg32_next(sunlit__sampler *s)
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
    sunlit__pcg32_next(s);
    s->state += sunlit__mix64(stream ^ 0xD1B54A32D192ED03ull);
    sunlit__pcg32_next(s);
    s->key = 0;
    s->index = sample_index;
    s->dimension = 0;
    s->kind = SUNLIT__SAMPLER_INDEPENDENT;
}

static inline uint32_t sunlit__reverse_bits32(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
    x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
    return (x >> 16) | (x << 16);
}

/* Burley 2020, listing 2 (his improved constants): a Laine-Karras style
 * permutation, in which output bit j depends on input bits 0..j only
 * (adding and xoring multiples by even numbers carry upwards only). */
static inline uint32_t sunlit__laine_karras(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

/* Burley 2020, listing 3: Laine-Karras on the reversed bits, so bit j (from
 * the top) is flipped by a function of the bits above it - Owen's nested
 * uniform scramble in base 2, from a 32-bit seed. */
static inline uint32_t sunlit__nested_uniform_scramble(uint32_t x, uint32_t seed)
{
    return sunlit__reverse_bits32(sunlit__laine_karras(sunlit__reverse_bits32(x), seed));
}

/* Sobol's second dimension (Burley 2020, listing 1, dimension 1): the
 * direction numbers v_0 = 2^31, v_k = v_(k-1) ^ (v_(k-1) >> 1). */
static inline uint32_t sunlit__sobol_dim1(uint32_t index)
{
    uint32_t v = 0x80000000u, x = 0;
    for (; index; index >>= 1, v ^= v >> 1)
        if (index & 1u)
            x ^= v;
    return x;
}

/* A 64-bit hash of a key and a number (SplitMix64). */
static inline uint64_t sunlit__sobol_hash(uint64_t key, uint64_t n)
{
    return sunlit__mix64(key ^ sunlit__mix64(n * 0xD6E8FEB86659FD93ull + 0x632BE59BD9B4E019ull));
}

/* Coordinate `dimension` of the sampler's sample, 32 bits: dimension
 * 2 p + c is coordinate c of pair p. */
static inline uint32_t sunlit__sobol_u32(const sunlit__sampler *s, uint32_t dimension)
{
    const uint32_t pair = dimension >> 1, c = dimension & 1u;
    const uint64_t h = sunlit__sobol_hash(s->key, pair);
    /* One index shuffle per pair, the same for both its coordinates (the
     * 2D nets need the pair's points from one block of indices). */
    const uint32_t index = sunlit__nested_uniform_scramble(s->index, (uint32_t)h);
    const uint32_t x = c ? sunlit__sobol_dim1(index) : sunlit__reverse_bits32(index);
    const uint32_t seed = c ? (uint32_t)sunlit__mix64(h) : (uint32_t)(h >> 32);
    return sunlit__nested_uniform_scramble(x, seed);
}

/* The Sobol sampler's replicates per pixel, and the one a sample belongs
 * to (the film keeps replicate 0's sums beside the total for the error). */
#define SUNLIT__SOBOL_REPLICATES 2u
static inline uint32_t sunlit__sobol_replicate(uint32_t sample_index)
{
    return sample_index % SUNLIT__SOBOL_REPLICATES;
}

/* A Sobol sampler on sample `sample_index` of pixel (x, y) of the full
 * image, dimension 0 next: point sample_index / 2 of the pixel's replicate
 * sample_index mod 2. */
static inline void sunlit__sampler_start_sobol(sunlit__sampler *s, uint32_t x, uint32_t y,
                                               uint32_t sample_index, uint64_t seed)
{
    const uint64_t pixel_key = sunlit__mix64(seed ^ sunlit__mix64(((uint64_t)y << 32) | x) ^
                                             0x5851F42D4C957F2Dull);
    s->state = 0;
    s->increment = 1;
    s->key = sunlit__mix64(pixel_key + sunlit__sobol_replicate(sample_index));
    s->index = sample_index / SUNLIT__SOBOL_REPLICATES;
    s->dimension = 0;
    s->kind = SUNLIT__SAMPLER_SOBOL;
}

/* Either kind (SUNLIT__SAMPLER_*; anything else is independent). */
static inline void sunlit__sampler_start_kind(sunlit__sampler *s, int kind, uint32_t x,
                                              uint32_t y, uint32_t sample_index, uint64_t seed)
{
    if (kind == SUNLIT__SAMPLER_SOBOL)
        sunlit__sampler_start_sobol(s, x, y, sample_index, seed);
    else
        sunlit__sampler_start(s, x, y, sample_index, seed);
}

/* Where the next number comes from: the Sobol sampler's dimension counter
 * (the independent sampler's stream has no dimensions: a no-op, which
 * keeps its images as they were). */
static inline void sunlit__sampler_set_dimension(sunlit__sampler *s, uint32_t dimension)
{
    s->dimension = dimension;
}

static inline uint32_t sunlit__sampler_next_u32(sunlit__sampler *s)
{
    if (s->kind == SUNLIT__SAMPLER_SOBOL)
        return sunlit__sobol_u32(s, s->dimension++);
    return sunlit__pcg32_next(s);
}

/* A uniform float in [0, 1): the top 24 bits, so 1 is never returned. */
static inline float sunlit__sampler_next(sunlit__sampler *s)
{
    return (float)(sunlit__sampler_next_u32(s) >> 8) * 0x1p-24f;
}

#endif
