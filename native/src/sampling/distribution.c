/*
 * distribution.c — piecewise-constant 1D and 2D distributions (see
 * sampling.h). Sampling inverts the cumulative distribution by binary
 * search; the remainder of u inside the chosen cell is kept so the caller
 * can place the sample inside the cell without spending another number
 * (PBRT 3rd ed., section 13.6.7).
 */
#include "sampling.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

sunlit_status sunlit__distribution_1d_init(sunlit__distribution_1d *d, const double *weights,
                                           int count)
{
    memset(d, 0, sizeof *d);
    if (count < 1 || !weights)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "distribution: needs at least one weight, got %d", count);
    for (int k = 0; k < count; ++k)
        if (!(weights[k] >= 0.0) || !isfinite(weights[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "distribution: weight %d is %g, expected a finite value >= 0",
                                k, weights[k]);
    d->weight = sunlit__alloc_array((size_t)count, sizeof(double), "distribution weights");
    d->cdf = sunlit__alloc_array((size_t)count + 1, sizeof(double), "distribution cdf");
    if (!d->weight || !d->cdf) {
        sunlit__distribution_1d_free(d);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    d->count = count;
    memcpy(d->weight, weights, (size_t)count * sizeof(double));
    /* Kahan-free running sum is enough: weights are positive, so the cdf is
     * monotone and the relative rounding error is O(count * eps). */
    d->cdf[0] = 0.0;
    for (int k = 0; k < count; ++k)
        d->cdf[k + 1] = d->cdf[k] + weights[k];
    d->total = d->cdf[count];
    if (d->total > 0.0) {
        for (int k = 1; k <= count; ++k)
            d->cdf[k] /= d->total;
    } else {
        /* Nothing to prefer: fall back to uniform so sampling stays defined. */
        for (int k = 0; k < count; ++k)
            d->weight[k] = 1.0;
        for (int k = 1; k <= count; ++k)
            d->cdf[k] = (double)k / count;
    }
    d->cdf[count] = 1.0;
    return SUNLIT_OK;
}

void sunlit__distribution_1d_free(sunlit__distribution_1d *d)
{
    if (!d)
        return;
    free(d->weight);
    free(d->cdf);
    memset(d, 0, sizeof *d);
}

double sunlit__distribution_1d_pmf(const sunlit__distribution_1d *d, int k)
{
    if (k < 0 || k >= d->count)
        return 0.0;
    return d->cdf[k + 1] - d->cdf[k];
}

int sunlit__distribution_1d_sample_discrete(const sunlit__distribution_1d *d, double u,
                                            double *u_remapped)
{
    u = sunlit__clamp(u, 0.0, 1.0);
    /* Largest k with cdf[k] <= u, restricted to cells with mass: the search
     * runs over cdf[1..count-1] so k lands in [0, count - 1]. */
    return sunlit__distribution_1d_finish(d, u, sunlit__search_sorted(d->cdf, d->count, u),
                                          u_remapped);
}

int sunlit__distribution_1d_finish(const sunlit__distribution_1d *d, double u, int lo,
                                   double *u_remapped)
{
    /* u == cdf[lo] with an empty cell at lo (or u = 1): move to the next cell
     * that has mass, backwards if needed, so a zero-probability cell is never
     * returned. */
    while (lo < d->count - 1 && d->cdf[lo + 1] - d->cdf[lo] <= 0.0)
        ++lo;
    while (lo > 0 && d->cdf[lo + 1] - d->cdf[lo] <= 0.0)
        --lo;
    double width = d->cdf[lo + 1] - d->cdf[lo];
    if (u_remapped) {
        double r = width > 0.0 ? (u - d->cdf[lo]) / width : 0.5;
        /* Keep the remainder in [0, 1): rounding can reach 1 at a cell's end. */
        *u_remapped = sunlit__clamp(r, 0.0, 0x1.fffffffffffffp-1);
    }
    return lo;
}

double sunlit__distribution_1d_sample_continuous(const sunlit__distribution_1d *d, double u,
                                                 double *pdf)
{
    double r;
    int k = sunlit__distribution_1d_sample_discrete(d, u, &r);
    if (pdf)
        *pdf = sunlit__distribution_1d_pmf(d, k) * d->count;
    return (k + r) / d->count;
}

double sunlit__distribution_1d_pdf(const sunlit__distribution_1d *d, double x)
{
    if (!(x >= 0.0) || !(x <= 1.0))
        return 0.0;
    int k = (int)(x * d->count);
    if (k >= d->count)
        k = d->count - 1;
    return sunlit__distribution_1d_pmf(d, k) * d->count;
}

double sunlit__distribution_1d_invert(const sunlit__distribution_1d *d, double x)
{
    x = sunlit__clamp(x, 0.0, 1.0);
    int k = (int)(x * d->count);
    if (k >= d->count)
        k = d->count - 1;
    double r = x * d->count - k;
    return d->cdf[k] + r * (d->cdf[k + 1] - d->cdf[k]);
}

sunlit_status sunlit__distribution_2d_init(sunlit__distribution_2d *d, const double *weights,
                                           int rows, int columns)
{
    memset(d, 0, sizeof *d);
    if (rows < 1 || columns < 1 || !weights)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "distribution: needs at least 1 x 1 cells, got %d x %d", rows,
                            columns);
    double *row_sums = sunlit__alloc_array((size_t)rows, sizeof(double), "distribution rows");
    d->conditional = sunlit__calloc_array((size_t)rows, sizeof *d->conditional,
                                          "distribution conditionals");
    if (!row_sums || !d->conditional) {
        free(row_sums);
        free(d->conditional);
        d->conditional = NULL;
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    d->rows = rows;
    d->columns = columns;
    sunlit_status status = SUNLIT_OK;
    for (int r = 0; r < rows && status == SUNLIT_OK; ++r) {
        status = sunlit__distribution_1d_init(&d->conditional[r],
                                              weights + (size_t)r * columns, columns);
        row_sums[r] = d->conditional[r].total;
    }
    if (status == SUNLIT_OK)
        status = sunlit__distribution_1d_init(&d->marginal, row_sums, rows);
    free(row_sums);
    if (status != SUNLIT_OK)
        sunlit__distribution_2d_free(d);
    return status;
}

void sunlit__distribution_2d_free(sunlit__distribution_2d *d)
{
    if (!d)
        return;
    if (d->conditional)
        for (int r = 0; r < d->rows; ++r)
            sunlit__distribution_1d_free(&d->conditional[r]);
    free(d->conditional);
    sunlit__distribution_1d_free(&d->marginal);
    memset(d, 0, sizeof *d);
}

double sunlit__distribution_2d_pmf(const sunlit__distribution_2d *d, int row, int column)
{
    if (row < 0 || row >= d->rows)
        return 0.0;
    return sunlit__distribution_1d_pmf(&d->marginal, row) *
           sunlit__distribution_1d_pmf(&d->conditional[row], column);
}

void sunlit__distribution_2d_sample_discrete(const sunlit__distribution_2d *d, double u0,
                                             double u1, int *row, int *column, double rem[2],
                                             double *pmf)
{
    int r = sunlit__distribution_1d_sample_discrete(&d->marginal, u0, &rem[0]);
    int c = sunlit__distribution_1d_sample_discrete(&d->conditional[r], u1, &rem[1]);
    *row = r;
    *column = c;
    if (pmf)
        *pmf = sunlit__distribution_2d_pmf(d, r, c);
}

void sunlit__distribution_2d_sample_continuous(const sunlit__distribution_2d *d, double u0,
                                               double u1, double x[2], double *pdf)
{
    int r, c;
    double rem[2], pmf;
    sunlit__distribution_2d_sample_discrete(d, u0, u1, &r, &c, rem, &pmf);
    x[0] = (r + rem[0]) / d->rows;
    x[1] = (c + rem[1]) / d->columns;
    if (pdf)
        *pdf = pmf * d->rows * d->columns;
}

double sunlit__distribution_2d_pdf(const sunlit__distribution_2d *d, const double x[2])
{
    if (!(x[0] >= 0.0 && x[0] <= 1.0 && x[1] >= 0.0 && x[1] <= 1.0))
        return 0.0;
    int r = (int)(x[0] * d->rows), c = (int)(x[1] * d->columns);
    if (r >= d->rows)
        r = d->rows - 1;
    if (c >= d->columns)
        c = d->columns - 1;
    return sunlit__distribution_2d_pmf(d, r, c) * d->rows * d->columns;
}

void sunlit__distribution_2d_invert(const sunlit__distribution_2d *d, const double x[2],
                                    double u[2])
{
    double x0 = sunlit__clamp(x[0], 0.0, 1.0);
    int r = (int)(x0 * d->rows);
    if (r >= d->rows)
        r = d->rows - 1;
    u[0] = sunlit__distribution_1d_invert(&d->marginal, x0);
    u[1] = sunlit__distribution_1d_invert(&d->conditional[r], x[1]);
}

/* ---- compact rows (sampling.h) ------------------------------------------ */

double sunlit__cdf32_build(const double *weights, int count, uint32_t *start)
{
    double total = 0.0;
    int positive = 0;
    for (int k = 0; k < count; ++k) {
        total += weights[k];
        positive += weights[k] > 0.0;
    }
    if (!(total > 0.0)) {
        for (int k = 0; k < count; ++k)
            start[k] = 0;
        return 0.0;
    }
    /* Ticks before cell k: one per positive cell before it, plus the rest
     * shared by the running sum. The running sum reaches `total` exactly at
     * the end (the same additions in the same order), so the ticks add up
     * to exactly positive + (TICKS - positive) = TICKS; floor keeps the
     * starts monotone and a zero-weight cell as wide as nothing. */
    const double shared = SUNLIT__CDF32_TICKS - positive;
    double running = 0.0;
    int before = 0;
    for (int k = 0; k < count; ++k) {
        double ticks = before + floor(running / total * shared);
        start[k] = (uint32_t)ticks;
        running += weights[k];
        before += weights[k] > 0.0;
    }
    return total;
}

static inline double cdf32_end(const uint32_t *start, int count, int k)
{
    return k + 1 < count ? (double)start[k + 1] : SUNLIT__CDF32_TICKS;
}

double sunlit__cdf32_pmf(const uint32_t *start, int count, int k)
{
    if (k < 0 || k >= count)
        return 0.0;
    return (cdf32_end(start, count, k) - start[k]) / SUNLIT__CDF32_TICKS;
}

int sunlit__cdf32_sample(const uint32_t *start, int count, double u, double *remainder)
{
    /* t in [0, TICKS): the tick drawn is floor(t), owned by the last cell
     * whose start is <= it (cells of no tick share their start with the
     * next cell and are skipped by "last"). */
    double t = sunlit__cdf32_tick(u);
    int k = sunlit__search_sorted_u32(start, count, (uint32_t)t);
    if (remainder)
        *remainder = sunlit__cdf32_remainder(start, count, k, t);
    return k;
}

double sunlit__cdf32_tick(double u)
{
    double t = sunlit__clamp(u, 0.0, 1.0) * SUNLIT__CDF32_TICKS;
    return t < SUNLIT__CDF32_TICKS ? t : SUNLIT__CDF32_TICKS - 0.5;
}

double sunlit__cdf32_remainder(const uint32_t *start, int count, int k, double t)
{
    double width = cdf32_end(start, count, k) - start[k];
    double r = width > 0.0 ? (t - start[k]) / width : 0.5;
    return sunlit__clamp(r, 0.0, 0x1.fffffffffffffp-1);
}
