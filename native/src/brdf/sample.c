/*
 * sample.c — importance sampling of a table (sunlit_brdf_sample/pdf).
 *
 * For every sigma node a 2D piecewise-constant distribution is built over
 * cells of the (theta, phi) sphere about the mirror direction: the table's
 * own intervals, refined to at least 64 x 64 cells, phi over the full
 * circle. A cell's weight is the mean over 3 x 3 points of
 * luminance(pi f_r) * max(0, cos theta_o), times the cell's solid angle
 * (cos theta_a - cos theta_b) * (phi_b - phi_a) — the Jacobian sin(theta) of
 * the parametrisation, integrated. Inside a cell w_o is uniform in solid
 * angle (uniform in cos theta and phi), so pdf_w = P(cell) / solid angle,
 * bounded even at the pole theta = 0.
 *
 * Every cell gets a floor of 1e-3 of the mean cell weight, so pdf_w > 0
 * wherever the BRDF may be non-zero (a cell whose 9 points all miss a thin
 * sliver above the horizon must not be unreachable: that would bias MIS).
 *
 * Between two sigma nodes the sampler picks node k with probability 1 - t
 * and node k + 1 with probability t (t the linear interpolation weight of
 * the table); pdf_w is the same mixture (1 - t) p_k + t p_{k+1}, evaluated
 * on the shared cell grid, so the density reported is exactly the density
 * sampled (this is the "choose a slice by its interpolation weight" scheme).
 */
#include "brdf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SUNLIT__MIN_SAMPLING_CELLS 64
#define SUNLIT__CELL_FLOOR 1e-3

void sunlit__brdf_release_sampler(sunlit_brdf *b)
{
    sunlit__brdf_sampler *s = &b->sampler;
    if (s->slice) {
        for (int is = 0; is < b->n[0]; ++is)
            sunlit__distribution_2d_free(&s->slice[is]);
        free(s->slice);
    }
    free(s->theta_edges);
    free(s->phi_edges);
    free(s->cell_solid_angle);
    memset(s, 0, sizeof *s);
}

/* Refine the intervals of nodes[0..count-1] so there are at least `minimum`
 * cells; returns a new edges array and its number of cells. */
static double *refine(const double *nodes, int count, int minimum, int *cells)
{
    int intervals = count - 1;
    int factor = (minimum + intervals - 1) / intervals;
    if (factor < 1)
        factor = 1;
    *cells = intervals * factor;
    double *edges = sunlit__alloc_array((size_t)*cells + 1, sizeof(double), "sampling edges");
    if (!edges)
        return NULL;
    int e = 0;
    for (int k = 0; k < intervals; ++k)
        for (int j = 0; j < factor; ++j)
            edges[e++] = nodes[k] + (nodes[k + 1] - nodes[k]) * j / factor;
    edges[e] = nodes[intervals];
    return edges;
}

/* Append x to list if it is larger than the last entry. */
static void push_node(double *list, int *count, double x)
{
    if (*count == 0 || x > list[*count - 1] + 1e-12)
        list[(*count)++] = x;
}

sunlit_status sunlit__brdf_build_sampler(sunlit_brdf *b)
{
    sunlit__brdf_release_sampler(b);
    sunlit__brdf_sampler *s = &b->sampler;
    const int nt = b->n[1], np = b->n[2];
    const double two_pi = 2.0 * SUNLIT__PI;

    double *theta_nodes = sunlit__alloc_array((size_t)nt + 2, sizeof(double), "sampling nodes");
    double *phi_nodes = sunlit__alloc_array((size_t)np * 2 + 3, sizeof(double), "sampling nodes");
    if (!theta_nodes || !phi_nodes) {
        free(theta_nodes);
        free(phi_nodes);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    int tcount = 0, pcount = 0;
    push_node(theta_nodes, &tcount, 0.0);
    for (int k = 0; k < nt; ++k)
        push_node(theta_nodes, &tcount, b->axis[1][k]);
    push_node(theta_nodes, &tcount, SUNLIT__PI);

    push_node(phi_nodes, &pcount, 0.0);
    if (b->phi_mirrored) {
        for (int k = 0; k < np; ++k)
            push_node(phi_nodes, &pcount, b->axis[2][k]);
        push_node(phi_nodes, &pcount, SUNLIT__PI);
        for (int k = np - 1; k >= 0; --k)
            push_node(phi_nodes, &pcount, two_pi - b->axis[2][k]);
    } else {
        for (int k = 0; k < np; ++k)
            push_node(phi_nodes, &pcount, b->axis[2][k]);
    }
    push_node(phi_nodes, &pcount, two_pi);

    s->theta_edges = refine(theta_nodes, tcount, SUNLIT__MIN_SAMPLING_CELLS, &s->theta_cells);
    s->phi_edges = refine(phi_nodes, pcount, SUNLIT__MIN_SAMPLING_CELLS, &s->phi_cells);
    free(theta_nodes);
    free(phi_nodes);
    if (!s->theta_edges || !s->phi_edges) {
        sunlit__brdf_release_sampler(b);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    const int rows = s->theta_cells, columns = s->phi_cells;
    const size_t cells = (size_t)rows * columns;
    s->cell_solid_angle = sunlit__alloc_array(cells, sizeof(double), "sampling solid angles");
    double *weights = sunlit__alloc_array(cells, sizeof(double), "sampling weights");
    s->slice = sunlit__calloc_array((size_t)b->n[0], sizeof *s->slice, "sampling slices");
    if (!s->cell_solid_angle || !weights || !s->slice) {
        free(weights);
        sunlit__brdf_release_sampler(b);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < columns; ++c)
            s->cell_solid_angle[(size_t)r * columns + c] =
                (cos(s->theta_edges[r]) - cos(s->theta_edges[r + 1])) *
                (s->phi_edges[c + 1] - s->phi_edges[c]);

    sunlit_status status = SUNLIT_OK;
    for (int is = 0; is < b->n[0] && status == SUNLIT_OK; ++is) {
        double sigma = b->axis[0][is];
        double cos_s = cos(sigma), sin_s = sin(sigma);
        double total = 0.0;
        for (int r = 0; r < rows; ++r) {
            double ta = s->theta_edges[r], tb = s->theta_edges[r + 1];
            for (int c = 0; c < columns; ++c) {
                double pa = s->phi_edges[c], pb = s->phi_edges[c + 1];
                double sum = 0.0;
                for (int i = 0; i < 3; ++i) {
                    double theta = ta + (tb - ta) * (i + 0.5) / 3.0;
                    for (int j = 0; j < 3; ++j) {
                        double phi = pa + (pb - pa) * (j + 0.5) / 3.0;
                        double height = sunlit__brdf_cos_out(cos_s, sin_s, theta, phi);
                        if (height <= 0.0)
                            continue;
                        double rgb[3];
                        sunlit__brdf_lookup_slice(b, is, theta, phi, rgb);
                        sum += sunlit__luminance_d(rgb) * height;
                    }
                }
                double w = fmax(0.0, sum / 9.0) * s->cell_solid_angle[(size_t)r * columns + c];
                weights[(size_t)r * columns + c] = w;
                total += w;
            }
        }
        double floor_weight = SUNLIT__CELL_FLOOR * total / (double)cells;
        for (size_t k = 0; k < cells; ++k)
            weights[k] += floor_weight;
        status = sunlit__distribution_2d_init(&s->slice[is], weights, rows, columns);
    }
    free(weights);
    if (status != SUNLIT_OK) {
        sunlit__brdf_release_sampler(b);
        return status;
    }
    return SUNLIT_OK;
}

/* Index of the cell of x among edges[0..cells], clamped. */
static int find_cell(const double *edges, int cells, double x)
{
    if (x <= edges[0])
        return 0;
    if (x >= edges[cells])
        return cells - 1;
    return sunlit__search_sorted(edges, cells, x);
}

/* The two sigma nodes and the weight t of the second (t = 0: only the first). */
static void sigma_mix(const sunlit_brdf *b, double sigma, int *k0, int *k1, double *t)
{
    const double *axis = b->axis[0];
    int n = b->n[0];
    if (n == 1 || sigma <= axis[0]) {
        *k0 = *k1 = 0;
        *t = 0.0;
        return;
    }
    if (sigma >= axis[n - 1]) {
        *k0 = *k1 = n - 1;
        *t = 0.0;
        return;
    }
    int lo = sunlit__search_sorted(axis, n - 1, sigma);
    *k0 = lo;
    *k1 = lo + 1;
    *t = (sigma - axis[lo]) / (axis[lo + 1] - axis[lo]);
}

static double mixture_pdf(const sunlit_brdf *b, int k0, int k1, double t, int row, int column)
{
    const sunlit__brdf_sampler *s = &b->sampler;
    double area = s->cell_solid_angle[(size_t)row * s->phi_cells + column];
    if (!(area > 0.0))
        return 0.0;
    double p = (1.0 - t) * sunlit__distribution_2d_pmf(&s->slice[k0], row, column);
    if (t > 0.0)
        p += t * sunlit__distribution_2d_pmf(&s->slice[k1], row, column);
    return p / area;
}

static sunlit_status check_ready(const sunlit_brdf *b, const char *fn)
{
    if (!b)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL handle", fn);
    if (!b->sampler_ready || !b->sampler.slice)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the sampling tables are stale; call sunlit_brdf_prepare after "
                            "changing values",
                            fn);
    return SUNLIT_OK;
}

/* The sampler without validation (the material module's fast path): b
 * prepared, wi unit with wi.z > 0. */
void sunlit__brdf_sample_unchecked(const sunlit_brdf *brdf, const double wi[3], double u1,
                                   double u2, double wo[3], double *pdf_w)
{
    double sigma = atan2(hypot(wi[0], wi[1]), wi[2]);
    double psi = (wi[0] == 0.0 && wi[1] == 0.0) ? 0.0 : atan2(wi[1], wi[0]);
    int k0, k1;
    double t;
    sigma_mix(brdf, sigma, &k0, &k1, &t);
    u1 = sunlit__clamp(u1, 0.0, 1.0);
    int chosen = k0;
    if (t > 0.0) {
        if (u1 < 1.0 - t) {
            u1 /= (1.0 - t);
        } else {
            u1 = (u1 - (1.0 - t)) / t;
            chosen = k1;
        }
        u1 = sunlit__clamp(u1, 0.0, 0x1.fffffffffffffp-1);
    }
    const sunlit__brdf_sampler *s = &brdf->sampler;
    int row, column;
    double rem[2];
    sunlit__distribution_2d_sample_discrete(&s->slice[chosen], u1, u2, &row, &column, rem, NULL);
    double ca = cos(s->theta_edges[row]), cb = cos(s->theta_edges[row + 1]);
    double cos_t = ca - rem[0] * (ca - cb);
    double theta = acos(sunlit__clamp(cos_t, -1.0, 1.0));
    double phi = s->phi_edges[column] + rem[1] * (s->phi_edges[column + 1] - s->phi_edges[column]);
    double wi_unit[3];
    sunlit__brdf_from_angles(sigma, psi, theta, phi, wi_unit, wo);
    *pdf_w = mixture_pdf(brdf, k0, k1, t, row, column);
}

double sunlit__brdf_pdf_unchecked(const sunlit_brdf *brdf, const double wi[3],
                                  const double wo[3])
{
    double sigma, theta, phi;
    sunlit__brdf_to_angles(wi, wo, &sigma, &theta, &phi);
    int k0, k1;
    double t;
    sigma_mix(brdf, sigma, &k0, &k1, &t);
    const sunlit__brdf_sampler *s = &brdf->sampler;
    int row = find_cell(s->theta_edges, s->theta_cells, theta);
    int column = find_cell(s->phi_edges, s->phi_cells, phi);
    return mixture_pdf(brdf, k0, k1, t, row, column);
}

int sunlit__brdf_sampler_ready(const sunlit_brdf *brdf)
{
    return brdf && brdf->sampler_ready && brdf->sampler.slice;
}

sunlit_status sunlit_brdf_sample(const sunlit_brdf *brdf, const double wi[3], double u1,
                                 double u2, double wo[3], double *pdf_w, double rgb[3])
{
    sunlit_status status = check_ready(brdf, "sunlit_brdf_sample");
    if (status != SUNLIT_OK)
        return status;
    if (!wi || !wo || !pdf_w || !rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_sample: NULL argument");
    if (!(wi[2] > 0.0)) {
        wo[0] = wo[1] = 0.0;
        wo[2] = 1.0;
        *pdf_w = 0.0;
        rgb[0] = rgb[1] = rgb[2] = 0.0;
        return SUNLIT_OK;
    }
    sunlit__brdf_sample_unchecked(brdf, wi, u1, u2, wo, pdf_w);
    sunlit_brdf_evaluate(brdf, wi, wo, rgb);
    return SUNLIT_OK;
}

sunlit_status sunlit_brdf_pdf(const sunlit_brdf *brdf, const double wi[3], const double wo[3],
                              double *pdf_w)
{
    sunlit_status status = check_ready(brdf, "sunlit_brdf_pdf");
    if (status != SUNLIT_OK)
        return status;
    if (!wi || !wo || !pdf_w)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_pdf: NULL argument");
    if (!(wi[2] > 0.0)) {
        *pdf_w = 0.0;
        return SUNLIT_OK;
    }
    *pdf_w = sunlit__brdf_pdf_unchecked(brdf, wi, wo);
    return SUNLIT_OK;
}
