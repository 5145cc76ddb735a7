/*
 * sampling.h — piecewise-constant 1D and 2D distributions and the warps
 * that turn uniform numbers into directions. Pure math: no I/O, no state
 * beyond the tables a caller builds. Internal to the library (sunlit__*);
 * the renderer and the brdf module use it.
 *
 * The construction is the classic one of Pharr, Jakob, Humphreys,
 * "Physically Based Rendering", 3rd ed., section 13.6.7 (a marginal
 * distribution over rows and one conditional distribution per row), written
 * here for arbitrary non-negative cell weights.
 */
#ifndef SUNLIT_SAMPLING_H
#define SUNLIT_SAMPLING_H

#include "../core/core.h"

#include <stddef.h>
#include <stdint.h>

/* ---- the binary search (search.c) --------------------------------------- */

/* The largest k in [0, count - 1] with nodes[k] <= x, for count >= 1 nodes
 * in non-decreasing order; 0 when x < nodes[1] (x below nodes[0] or NaN
 * included). nodes[0] itself is never compared, so callers may pass an axis
 * whose first node is a sentinel. O(log count). Pure, thread-safe. The one
 * binary search of the library: distributions, BRDF axes, panorama rows,
 * time-zone transitions. */
int sunlit__search_sorted(const double *nodes, int count, double x);
int sunlit__search_sorted_u32(const uint32_t *nodes, int count, uint32_t x);
int sunlit__search_sorted_i64(const int64_t *nodes, int count, int64_t x);

/* A discrete distribution over n cells with weights w[k] >= 0, seen either
 * as discrete (cell k with probability w[k] / sum) or as a piecewise-constant
 * density over [0, 1) with n equal cells. */
typedef struct sunlit__distribution_1d {
    int count;
    double *weight; /* count values, as given */
    double *cdf;    /* count + 1 values, cdf[0] = 0, cdf[count] = 1 */
    double total;   /* sum of the weights before normalisation */
} sunlit__distribution_1d;

/* Build from count >= 1 weights (finite, >= 0). All-zero weights give the
 * uniform distribution (total = 0 tells the caller). Fails with
 * SUNLIT_ERROR_INVALID_ARGUMENT on a negative or non-finite weight and
 * SUNLIT_ERROR_OUT_OF_MEMORY. */
sunlit_status sunlit__distribution_1d_init(sunlit__distribution_1d *d, const double *weights,
                                           int count);
void sunlit__distribution_1d_free(sunlit__distribution_1d *d);

/* Probability of cell k (0 outside [0, count)). */
double sunlit__distribution_1d_pmf(const sunlit__distribution_1d *d, int k);

/* Draw a cell from u in [0, 1): returns k with cdf[k] <= u < cdf[k+1] (cells
 * of zero probability are never returned), and the position of u inside
 * that cell's cdf interval, uniform in [0, 1), in *u_remapped (may be NULL). */
int sunlit__distribution_1d_sample_discrete(const sunlit__distribution_1d *d, double u,
                                            double *u_remapped);

/* The continuous view over [0, 1): x = (k + u_remapped) / count, *pdf the
 * density at x (count * pmf(k)). */
double sunlit__distribution_1d_sample_continuous(const sunlit__distribution_1d *d, double u,
                                                 double *pdf);
double sunlit__distribution_1d_pdf(const sunlit__distribution_1d *d, double x);

/* The inverse of sample_continuous: the u that maps to x in [0, 1]. */
double sunlit__distribution_1d_invert(const sunlit__distribution_1d *d, double x);

/* rows x columns cells, weights row-major (weight[row * columns + column]). */
typedef struct sunlit__distribution_2d {
    int rows, columns;
    sunlit__distribution_1d marginal;     /* over rows, weight = row sum */
    sunlit__distribution_1d *conditional; /* one per row, over columns */
} sunlit__distribution_2d;

sunlit_status sunlit__distribution_2d_init(sunlit__distribution_2d *d, const double *weights,
                                           int rows, int columns);
void sunlit__distribution_2d_free(sunlit__distribution_2d *d);

/* Discrete: cell (row, column) from (u0, u1), with the in-cell remainders in
 * rem[2] (uniform in [0, 1)^2) and the cell's probability as return value
 * through *pmf. */
void sunlit__distribution_2d_sample_discrete(const sunlit__distribution_2d *d, double u0,
                                             double u1, int *row, int *column, double rem[2],
                                             double *pmf);
double sunlit__distribution_2d_pmf(const sunlit__distribution_2d *d, int row, int column);

/* Continuous over [0, 1)^2: x[0] along rows, x[1] along columns; density
 * with respect to area in the unit square. */
void sunlit__distribution_2d_sample_continuous(const sunlit__distribution_2d *d, double u0,
                                               double u1, double x[2], double *pdf);
double sunlit__distribution_2d_pdf(const sunlit__distribution_2d *d, const double x[2]);
/* The inverse of sample_continuous. */
void sunlit__distribution_2d_invert(const sunlit__distribution_2d *d, const double x[2],
                                    double u[2]);

/* The part of sample_discrete after its search: from lo, the largest k
 * with cdf[k] <= u (sunlit__search_sorted over cdf, count), the cell with
 * mass and the remainder. Shared with the guided search. */
int sunlit__distribution_1d_finish(const sunlit__distribution_1d *d, double u, int lo,
                                   double *u_remapped);

/* ---- compact rows: a cdf in 32-bit fixed point -------------------------- */

/* A discrete distribution over count cells held as count uint32 starts of
 * a partition of SUNLIT__CDF32_TICKS ticks: cell k owns the ticks
 * [start[k], start[k + 1]) (the last one up to SUNLIT__CDF32_TICKS), so its
 * probability is exactly (its ticks) / SUNLIT__CDF32_TICKS and sampling,
 * which draws a tick, reproduces it exactly. 4 bytes per cell: the panorama
 * sampler's conditional rows (an 8192 x 4096 map in 128 MiB). Every cell of
 * positive weight gets at least one tick (so a pixel that carries light can
 * always be drawn and its pdf is never 0) and the others are shared in
 * proportion to the weights: probability = w/S to within
 * count / SUNLIT__CDF32_TICKS. Zero-weight cells get no tick and are never
 * drawn. (PBRT 3rd ed. 13.6.7 holds the same cdf in floats, whose spacing
 * near 1 is 6e-8: the pixels after a sun in its row would get 0 or a
 * multiple of it, far from their weight.) */
#define SUNLIT__CDF32_TICKS 4294967295.0 /* 2^32 - 1: every start fits in uint32 */

/* Fill start[0..count-1] from count >= 1 weights (finite, >= 0; not
 * checked: callers build them) and return their sum. All-zero weights give
 * every cell start 0 and the last cell all the ticks; the caller knows the
 * row is empty from the returned 0. */
double sunlit__cdf32_build(const double *weights, int count, uint32_t *start);
/* Probability of cell k. */
double sunlit__cdf32_pmf(const uint32_t *start, int count, int k);
/* Cell of u in [0, 1) and the position of u inside its ticks, in [0, 1),
 * into *remainder (may be NULL). */
int sunlit__cdf32_sample(const uint32_t *start, int count, double u, double *remainder);
/* Its two halves: the tick t in [0, TICKS) that u draws, and the remainder
 * of t inside cell k. */
double sunlit__cdf32_tick(double u);
double sunlit__cdf32_remainder(const uint32_t *start, int count, int k, double t);

/* ---- guide tables: where a cdf search starts (guide.c) ----------------- */

/* Chen's cutpoint method (H.-C. Chen and Y. Asau, "On generating random
 * variates from an empirical distribution", AIIE Transactions 6(2), 1974):
 * [0, 1) is cut into `cuts` equal intervals and, for each cut, the cell the
 * interval's first point falls in is stored; a draw then only searches the
 * cells between its interval's two cutpoints (on average 1 + count / cuts
 * of them). The guided calls return exactly what the unguided ones do. */

/* For the double cdf of a distribution_1d: guide[0..cuts], cuts >= 1. */
void sunlit__distribution_1d_guide_build(const sunlit__distribution_1d *d, int cuts, int *guide);
int sunlit__distribution_1d_sample_discrete_guided(const sunlit__distribution_1d *d,
                                                   const int *guide, int cuts, double u,
                                                   double *u_remapped);

/* For a cdf32 row: guide[0..cuts], cuts >= 1; cut j starts at tick
 * ceil(j 2^32 / cuts), so the cut of tick x is (x * cuts) >> 32, integer
 * arithmetic and exact. */
void sunlit__cdf32_guide_build(const uint32_t *start, int count, int cuts, uint32_t *guide);
int sunlit__cdf32_sample_guided(const uint32_t *start, int count, const uint32_t *guide, int cuts,
                                double u, double *remainder);

/* ---- warps: [0, 1)^2 to directions, with pdf per unit solid angle ------- */

/* Uniform on the unit sphere: pdf_w = 1 / (4 pi). */
void sunlit__warp_uniform_sphere(double u0, double u1, double w[3]);
double sunlit__warp_uniform_sphere_pdf_w(void);

/* Unit t and b completing unit n to a right-handed orthonormal frame
 * (t, b, n), continuous everywhere but across n.z = 0's sign change: Duff,
 * Burgess, Christensen, Hery, Kensler, Liani, Villemin, "Building an
 * Orthonormal Basis, Revisited", JCGT 6(1), 2017, listing 3. */
void sunlit__orthonormal_basis(const float n[3], float t[3], float b[3]);

/* Uniform on the hemisphere z >= 0: pdf_w = 1 / (2 pi). */
void sunlit__warp_uniform_hemisphere(double u0, double u1, double w[3]);
double sunlit__warp_uniform_hemisphere_pdf_w(const double w[3]);

/* Cosine-weighted on z >= 0 (Malley's method: a uniform disc lifted to the
 * hemisphere, PBRT 3rd ed. 13.6.3): pdf_w = cos(theta) / pi. The inverse
 * returns the (u0, u1) that map to w. */
void sunlit__warp_cosine_hemisphere(double u0, double u1, double w[3]);
double sunlit__warp_cosine_hemisphere_pdf_w(const double w[3]);
void sunlit__warp_cosine_hemisphere_invert(const double w[3], double u[2]);

/* Concentric square-to-disc map of Shirley and Chiu 1997 ("A low distortion
 * map between disk and square") and its inverse. */
void sunlit__warp_concentric_disc(double u0, double u1, double p[2]);
void sunlit__warp_concentric_disc_invert(const double p[2], double u[2]);

#endif
