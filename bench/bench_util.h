/*
 * bench_util.h — what the benchmarks share: a monotonic clock and a small
 * deterministic random source, so that runs are comparable and repeatable.
 * Header-only: each benchmark is one program built from one file.
 */
#ifndef SUNLIT_BENCH_UTIL_H
#define SUNLIT_BENCH_UTIL_H

#include <stdint.h>
#include <time.h>

/* Seconds on the monotonic clock (CLOCK_MONOTONIC: not moved by clock
 * changes), for differences only. */
static inline double bench_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* CPU seconds of the whole process (CLOCK_PROCESS_CPUTIME_ID: every
 * thread), for differences only: on a machine shared with other work a
 * phase's CPU time moves far less than its wall time. */
static inline double bench_cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* A uniform double in [0, 1) from a xorshift64* generator (Vigna 2016,
 * "An experimental exploration of Marsaglia's xorshift generators"); the
 * fixed seed makes every run draw the same numbers. */
static inline double bench_uniform(void)
{
    static uint64_t state = 0x9E3779B97F4A7C15ULL;
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return (double)((state * 0x2545F4914F6CDD1DULL) >> 11) * 0x1.0p-53;
}

#endif
