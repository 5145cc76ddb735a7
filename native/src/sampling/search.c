/*
 * search.c — the one binary search over sorted arrays that every module
 * uses (sampling.h): cdf inversion in the distributions, the cell of an
 * angle on a BRDF table's axis, the pixel of a panorama sampler's row, a
 * changed pixel among an environment's sorted indices.
 *
 * One loop, written once as a macro and instantiated for the three element
 * types the callers hold. Invariant: nodes[lo] <= x or lo == 0, and the
 * answer lies in [lo, hi); each step halves [lo, hi).
 */
#include "sampling.h"

#define SUNLIT__SEARCH_BODY                                                 \
    int lo = 0, hi = count;                                                 \
    while (hi - lo > 1) {                                                   \
        int mid = lo + (hi - lo) / 2;                                       \
        if (nodes[mid] <= x)                                                \
            lo = mid;                                                       \
        else                                                                \
            hi = mid;                                                       \
    }                                                                       \
    return lo

int sunlit__search_sorted(const double *nodes, int count, double x)
{
    SUNLIT__SEARCH_BODY;
}

int sunlit__search_sorted_u32(const uint32_t *nodes, int count, uint32_t x)
{
    SUNLIT__SEARCH_BODY;
}

int sunlit__search_sorted_i64(const int64_t *nodes, int count, int64_t x)
{
    SUNLIT__SEARCH_BODY;
}
