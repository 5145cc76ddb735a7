/*
 * guide.c — cutpoint tables that start the cdf searches next to their
 * answer (sampling.h; Chen & Asau 1974). A guide is monotone: the cell of a
 * point is non-decreasing in the point, so the cell of any point of cut j
 * lies between guide[j] (the cell of the cut's first point) and
 * guide[j + 1] (that of the next cut's first point, or the last cell), and
 * the one binary search (search.c) runs over that bracket only. The answer
 * is the bracket search's, which is the full search's: the guided calls
 * return bit for bit what the unguided ones return.
 */
#include "sampling.h"

/* ---- the double cdf of a distribution_1d ---------------------------------- */

void sunlit__distribution_1d_guide_build(const sunlit__distribution_1d *d, int cuts, int *guide)
{
    /* guide[j] = search_sorted(cdf, count, j / cuts), by one walk. */
    int k = 0;
    for (int j = 0; j < cuts; ++j) {
        double x = (double)j / cuts;
        while (k + 1 < d->count && d->cdf[k + 1] <= x)
            ++k;
        guide[j] = k;
    }
    guide[cuts] = d->count - 1;
}

int sunlit__distribution_1d_sample_discrete_guided(const sunlit__distribution_1d *d,
                                                   const int *guide, int cuts, double u,
                                                   double *u_remapped)
{
    u = sunlit__clamp(u, 0.0, 1.0);
    if (!(u == u)) /* NaN: the full search would find cell 0 */
        return sunlit__distribution_1d_finish(d, u, 0, u_remapped);
    int j = (int)(u * cuts);
    if (j >= cuts)
        j = cuts - 1;
    /* u * cuts is rounded: widen the bracket until it provably holds the
     * answer (cdf[lo] <= u, cdf[hi + 1] > u), one step at most in practice. */
    int lo = guide[j], hi = guide[j + 1];
    while (lo > 0 && d->cdf[lo] > u)
        --lo;
    while (hi < d->count - 1 && d->cdf[hi + 1] <= u)
        ++hi;
    int k = lo + sunlit__search_sorted(d->cdf + lo, hi - lo + 1, u);
    return sunlit__distribution_1d_finish(d, u, k, u_remapped);
}

/* ---- cdf32 rows ------------------------------------------------------------- */

/* The first tick of cut j: ceil(j 2^32 / cuts), so that tick x is in cut
 * (x cuts) >> 32. */
static inline uint64_t cut_first_tick(int j, int cuts)
{
    return (((uint64_t)j << 32) + (uint64_t)cuts - 1) / (uint64_t)cuts;
}

void sunlit__cdf32_guide_build(const uint32_t *start, int count, int cuts, uint32_t *guide)
{
    /* guide[j] = the owner of the cut's first tick: the last cell whose
     * start is <= it (search_sorted_u32's answer). */
    int k = 0;
    for (int j = 0; j < cuts; ++j) {
        uint64_t x = cut_first_tick(j, cuts);
        while (k + 1 < count && start[k + 1] <= x)
            ++k;
        guide[j] = (uint32_t)k;
    }
    guide[cuts] = (uint32_t)(count - 1);
}

int sunlit__cdf32_sample_guided(const uint32_t *start, int count, const uint32_t *guide, int cuts,
                                double u, double *remainder)
{
    double t = sunlit__cdf32_tick(u);
    uint32_t x = (uint32_t)t;
    int j = (int)(((uint64_t)x * (uint64_t)cuts) >> 32);
    int lo = (int)guide[j], hi = (int)guide[j + 1];
    int k = lo + sunlit__search_sorted_u32(start + lo, hi - lo + 1, x);
    if (remainder)
        *remainder = sunlit__cdf32_remainder(start, count, k, t);
    return k;
}
