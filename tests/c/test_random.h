/*
 * test_random.h — a small deterministic generator of uniform numbers for
 * the C tests' own random inputs (xorshift64*: Vigna, "An experimental
 * exploration of Marsaglia's xorshift generators, scrambled", ACM TOMS 42(4),
 * 2016). Reproducible, so a failing test fails again. Seed it non-zero.
 */
#ifndef SUNLIT_TEST_RANDOM_H
#define SUNLIT_TEST_RANDOM_H

#include <stdint.h>

/* A uniform number in [0, 1) (53 bits), advancing *state. */
static inline double test_next_uniform(uint64_t *state)
{
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    return (double)((*state * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}

#endif
