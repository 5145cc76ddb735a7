/*
 * table.c — the sunlit_brdf handle: axes, node values, and trilinear
 * evaluation in the paper's (sigma, theta, phi) coordinates (see brdf.h for
 * the frame).
 */
#include "brdf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Limits that keep a wild count from a file from becoming an allocation:
 * 4096 nodes per axis is 0.02 degree spacing, far beyond any gonioreflectometer;
 * 2^26 nodes are 1.5 GiB of doubles. */
#define SUNLIT__BRDF_MAX_AXIS 4096
#define SUNLIT__BRDF_MAX_NODES ((size_t)1 << 26)

static const char *const axis_names[3] = {"sigma", "theta", "phi"};

sunlit_status sunlit__brdf_new(const int n[3], const double *const axes[3], const char *what,
                               sunlit_brdf **out)
{
    /* Ranges in radians: sigma [0, pi/2], theta [0, pi], phi [0, 2 pi]; the
     * tolerance admits axes written in degrees with rounding. */
    const double upper[3] = {SUNLIT__PI / 2.0, SUNLIT__PI, 2.0 * SUNLIT__PI};
    const int minimum[3] = {1, 2, 1};
    const double slack = 1e-9;
    size_t nodes = 1;
    for (int a = 0; a < 3; ++a) {
        if (n[a] < minimum[a] || n[a] > SUNLIT__BRDF_MAX_AXIS)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: the %s axis has %d values, expected %d to %d", what,
                                axis_names[a], n[a], minimum[a], SUNLIT__BRDF_MAX_AXIS);
        if (!axes[a])
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: the %s axis is NULL", what,
                                axis_names[a]);
        for (int k = 0; k < n[a]; ++k) {
            double v = axes[a][k];
            if (!isfinite(v) || v < -slack || v > upper[a] + slack)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: %s value %d is %g degrees, expected within [0, %g]",
                                    what, axis_names[a], k, v / SUNLIT__DEG,
                                    upper[a] / SUNLIT__DEG);
            if (k > 0 && !(v > axes[a][k - 1]))
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: %s values must increase, but value %d (%g) follows %g",
                                    what, axis_names[a], k, v / SUNLIT__DEG,
                                    axes[a][k - 1] / SUNLIT__DEG);
        }
        nodes *= (size_t)n[a];
    }
    if (nodes > SUNLIT__BRDF_MAX_NODES)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %d x %d x %d nodes exceed the limit of %zu", what, n[0], n[1],
                            n[2], SUNLIT__BRDF_MAX_NODES);

    sunlit_brdf *b = sunlit__calloc_array(1, sizeof *b, "brdf");
    if (!b)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    atomic_init(&b->references, 1); /* before any failure path destroys it */
    for (int a = 0; a < 3; ++a) {
        b->n[a] = n[a];
        b->axis[a] = sunlit__alloc_array((size_t)n[a], sizeof(double), "brdf axis");
        if (!b->axis[a]) {
            sunlit_brdf_destroy(b);
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        }
        for (int k = 0; k < n[a]; ++k)
            b->axis[a][k] = sunlit__clamp(axes[a][k], 0.0, upper[a]);
    }
    b->value = sunlit__calloc_array(nodes * 3, sizeof(double), "brdf values");
    b->pole = sunlit__calloc_array((size_t)n[0] * 3, sizeof(double), "brdf pole values");
    if (!b->value || !b->pole) {
        sunlit_brdf_destroy(b);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    /* Plane symmetry when the phi axis stays within [0, pi]. */
    b->phi_mirrored = b->axis[2][n[2] - 1] <= SUNLIT__PI + 1e-9;
    *out = b;
    return SUNLIT_OK;
}

sunlit_status sunlit_brdf_create(int n_sigma, const double *sigma_deg, int n_theta,
                                 const double *theta_deg, int n_phi, const double *phi_deg,
                                 sunlit_brdf **out)
{
    if (!out || !sigma_deg || !theta_deg || !phi_deg)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_create: NULL argument");
    const int n[3] = {n_sigma, n_theta, n_phi};
    const double *deg[3] = {sigma_deg, theta_deg, phi_deg};
    for (int a = 0; a < 3; ++a)
        if (n[a] < 1 || n[a] > SUNLIT__BRDF_MAX_AXIS)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "sunlit_brdf_create: the %s axis has %d values, expected 1 to %d",
                                axis_names[a], n[a], SUNLIT__BRDF_MAX_AXIS);
    double *rad[3] = {NULL, NULL, NULL};
    sunlit_status status = SUNLIT_OK;
    for (int a = 0; a < 3 && status == SUNLIT_OK; ++a) {
        rad[a] = sunlit__alloc_array((size_t)n[a], sizeof(double), "brdf axis");
        if (!rad[a])
            status = SUNLIT_ERROR_OUT_OF_MEMORY;
        else
            for (int k = 0; k < n[a]; ++k)
                rad[a][k] = deg[a][k] * SUNLIT__DEG;
    }
    if (status == SUNLIT_OK) {
        const double *const axes[3] = {rad[0], rad[1], rad[2]};
        status = sunlit__brdf_new(n, axes, "sunlit_brdf_create", out);
    }
    for (int a = 0; a < 3; ++a)
        free(rad[a]);
    return status;
}

void sunlit_brdf_retain(sunlit_brdf *brdf)
{
    if (brdf)
        atomic_fetch_add_explicit(&brdf->references, 1, memory_order_relaxed);
}

int sunlit_brdf_reference_count(const sunlit_brdf *brdf)
{
    return brdf ? atomic_load(&((sunlit_brdf *)brdf)->references) : 0;
}

void sunlit_brdf_destroy(sunlit_brdf *brdf)
{
    sunlit_brdf_release(brdf);
}

void sunlit_brdf_release(sunlit_brdf *brdf)
{
    if (!brdf)
        return;
    /* acq_rel: every holder's use happens before the free. */
    if (atomic_fetch_sub_explicit(&brdf->references, 1, memory_order_acq_rel) != 1)
        return;
    for (int a = 0; a < 3; ++a)
        free(brdf->axis[a]);
    free(brdf->value);
    free(brdf->pole);
    sunlit__brdf_release_sampler(brdf);
    free(brdf);
}

sunlit_status sunlit_brdf_default_axes(int n_sigma, int n_theta, int n_phi, double *sigma_deg,
                                       double *theta_deg, double *phi_deg)
{
    if (!sigma_deg || !theta_deg || !phi_deg)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_default_axes: NULL argument");
    if (n_sigma < 2 || n_theta < 2 || n_phi < 2 || n_sigma > SUNLIT__BRDF_MAX_AXIS ||
        n_theta > SUNLIT__BRDF_MAX_AXIS || n_phi > SUNLIT__BRDF_MAX_AXIS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_default_axes: %d x %d x %d nodes, expected 2 to %d "
                            "per axis",
                            n_sigma, n_theta, n_phi, SUNLIT__BRDF_MAX_AXIS);
    /* sigma_k = 90 sin(90 k / (n-1)) degrees: steps of about 141/(n-1)
     * degrees at normal incidence, where BRDFs change slowly with sigma,
     * shrinking to about 111/(n-1)^2 at grazing incidence, where microfacet
     * lobes grow steeply (1 / cos terms) and linear interpolation needs
     * close nodes. The last node is exactly 90. */
    for (int k = 0; k < n_sigma; ++k)
        sigma_deg[k] = k == n_sigma - 1 ? 90.0 : 90.0 * sin(SUNLIT__PI / 2.0 * k / (n_sigma - 1));
    /* Quadratic spacing: the step grows linearly from 180/(n-1)^2 at the
     * mirror direction, where specular lobes are narrow, to about
     * 360/(n-1) at the back. */
    for (int k = 0; k < n_theta; ++k) {
        double t = (double)k / (n_theta - 1);
        theta_deg[k] = 180.0 * t * t;
    }
    for (int k = 0; k < n_phi; ++k)
        phi_deg[k] = 180.0 * k / (n_phi - 1);
    return SUNLIT_OK;
}

int sunlit_brdf_axis_size(const sunlit_brdf *brdf, sunlit_brdf_axis axis)
{
    if (!brdf || (int)axis < 0 || (int)axis > 2)
        return 0;
    return brdf->n[axis];
}

sunlit_status sunlit_brdf_axis_values(const sunlit_brdf *brdf, sunlit_brdf_axis axis,
                                      double *values, int capacity, int *count)
{
    if (!brdf || !count || (int)axis < 0 || (int)axis > 2)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_axis_values: NULL handle or count, or unknown axis");
    int n = brdf->n[axis];
    if (values) {
        if (capacity < n)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "sunlit_brdf_axis_values: the %s axis has %d values, capacity "
                                "is %d",
                                axis_names[axis], n, capacity);
        for (int k = 0; k < n; ++k)
            values[k] = brdf->axis[axis][k] / SUNLIT__DEG;
    }
    *count = n;
    return SUNLIT_OK;
}

size_t sunlit_brdf_memory_bytes(const sunlit_brdf *brdf)
{
    if (!brdf)
        return 0;
    size_t nodes = (size_t)brdf->n[0] * brdf->n[1] * brdf->n[2];
    size_t bytes = sizeof *brdf + nodes * 3 * sizeof(double) +
                   (size_t)(brdf->n[0] + brdf->n[1] + brdf->n[2]) * sizeof(double) +
                   (size_t)brdf->n[0] * 3 * sizeof(double);
    const sunlit__brdf_sampler *s = &brdf->sampler;
    if (s->slice) {
        size_t cells = (size_t)s->theta_cells * s->phi_cells;
        bytes += (size_t)(s->theta_cells + s->phi_cells + 2) * sizeof(double) +
                 cells * sizeof(double);
        /* Each slice: weights + cdf per row, and the marginal. */
        bytes += (size_t)brdf->n[0] *
                 (cells * 2 * sizeof(double) + (size_t)s->theta_cells * 3 * sizeof(double) +
                  (size_t)s->theta_cells * sizeof(sunlit__distribution_1d));
    }
    return bytes;
}

static sunlit_status check_index(const sunlit_brdf *b, int is, int it, int ip, const char *fn)
{
    if (!b)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL handle", fn);
    if (is < 0 || is >= b->n[0] || it < 0 || it >= b->n[1] || ip < 0 || ip >= b->n[2])
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: node (%d, %d, %d) outside the %d x %d x %d table", fn, is, it,
                            ip, b->n[0], b->n[1], b->n[2]);
    return SUNLIT_OK;
}

static int valid_rgb(const double rgb[3])
{
    for (int c = 0; c < 3; ++c)
        if (!(rgb[c] >= 0.0 && rgb[c] <= SUNLIT_BRDF_MAX_VALUE)) /* NaN fails too */
            return 0;
    return 1;
}

void sunlit__brdf_update_pole(sunlit_brdf *b, int is)
{
    /* The phi-average of the first theta row, each node weighted by the
     * half-widths of its neighbouring intervals (trapezoid rule over the
     * covered phi range). A single phi node is its own average. */
    const double *phi = b->axis[2];
    int np = b->n[2];
    double sum[3] = {0, 0, 0}, weight_sum = 0.0;
    for (int ip = 0; ip < np; ++ip) {
        double w;
        if (np == 1)
            w = 1.0;
        else if (ip == 0)
            w = 0.5 * (phi[1] - phi[0]);
        else if (ip == np - 1)
            w = 0.5 * (phi[np - 1] - phi[np - 2]);
        else
            w = 0.5 * (phi[ip + 1] - phi[ip - 1]);
        const double *v = b->value + sunlit__brdf_index(b, is, 0, ip);
        for (int c = 0; c < 3; ++c)
            sum[c] += w * v[c];
        weight_sum += w;
    }
    for (int c = 0; c < 3; ++c)
        b->pole[is * 3 + c] = weight_sum > 0.0 ? sum[c] / weight_sum : 0.0;
}

sunlit_status sunlit_brdf_set_value(sunlit_brdf *brdf, int i_sigma, int i_theta, int i_phi,
                                    const double rgb[3])
{
    sunlit_status status = check_index(brdf, i_sigma, i_theta, i_phi, "sunlit_brdf_set_value");
    if (status != SUNLIT_OK)
        return status;
    if (!rgb || !valid_rgb(rgb))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_set_value: values must be in [0, %g]",
                            SUNLIT_BRDF_MAX_VALUE);
    double *v = brdf->value + sunlit__brdf_index(brdf, i_sigma, i_theta, i_phi);
    for (int c = 0; c < 3; ++c)
        v[c] = rgb[c];
    if (i_theta == 0)
        sunlit__brdf_update_pole(brdf, i_sigma);
    brdf->sampler_ready = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_brdf_get_value(const sunlit_brdf *brdf, int i_sigma, int i_theta,
                                    int i_phi, double rgb[3])
{
    sunlit_status status = check_index(brdf, i_sigma, i_theta, i_phi, "sunlit_brdf_get_value");
    if (status != SUNLIT_OK)
        return status;
    if (!rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_get_value: NULL rgb");
    const double *v = brdf->value + sunlit__brdf_index(brdf, i_sigma, i_theta, i_phi);
    for (int c = 0; c < 3; ++c)
        rgb[c] = v[c];
    return SUNLIT_OK;
}

sunlit_status sunlit_brdf_set_values(sunlit_brdf *brdf, const double *rgb, size_t count)
{
    if (!brdf || !rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_set_values: NULL argument");
    size_t expected = (size_t)brdf->n[0] * brdf->n[1] * brdf->n[2] * 3;
    if (count != expected)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_set_values: got %zu values, expected %zu (%d x %d x %d "
                            "x 3)",
                            count, expected, brdf->n[0], brdf->n[1], brdf->n[2]);
    for (size_t k = 0; k < count; ++k)
        if (!(rgb[k] >= 0.0 && rgb[k] <= SUNLIT_BRDF_MAX_VALUE))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "sunlit_brdf_set_values: value %zu is %g, expected 0 to %g", k,
                                rgb[k], SUNLIT_BRDF_MAX_VALUE);
    memcpy(brdf->value, rgb, count * sizeof(double));
    for (int is = 0; is < brdf->n[0]; ++is)
        sunlit__brdf_update_pole(brdf, is);
    return sunlit_brdf_prepare(brdf);
}

sunlit_status sunlit_brdf_prepare(sunlit_brdf *brdf)
{
    if (!brdf)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_prepare: NULL handle");
    for (int is = 0; is < brdf->n[0]; ++is)
        sunlit__brdf_update_pole(brdf, is);
    sunlit_status status = sunlit__brdf_build_sampler(brdf);
    brdf->sampler_ready = status == SUNLIT_OK;
    return status;
}

/* Cell of x on a strictly increasing axis: *k and weight t of node k + 1,
 * clamped to the ends (t = 0 at or below the first node, k = n - 2, t = 1 at
 * or above the last). n >= 2. */
static void locate(const double *axis, int n, double x, int *k, double *t)
{
    if (x <= axis[0]) {
        *k = 0;
        *t = 0.0;
        return;
    }
    if (x >= axis[n - 1]) {
        *k = n - 2;
        *t = 1.0;
        return;
    }
    int lo = sunlit__search_sorted(axis, n - 1, x);
    *k = lo;
    *t = (x - axis[lo]) / (axis[lo + 1] - axis[lo]);
}

/* The phi interpolation: two node indices and the weight of the second. */
static void locate_phi(const sunlit_brdf *b, double phi, int *p0, int *p1, double *t)
{
    const double *axis = b->axis[2];
    int n = b->n[2];
    const double two_pi = 2.0 * SUNLIT__PI;
    phi = fmod(phi, two_pi);
    if (phi < 0.0)
        phi += two_pi;
    if (n == 1) {
        *p0 = *p1 = 0;
        *t = 0.0;
        return;
    }
    if (b->phi_mirrored) {
        /* Plane symmetry: f(phi) = f(2 pi - phi). */
        if (phi > SUNLIT__PI)
            phi = two_pi - phi;
        int k;
        locate(axis, n, phi, &k, t);
        *p0 = k;
        *p1 = k + 1;
        return;
    }
    /* Periodic: the wrap interval joins the last node to the first + 2 pi. */
    if (phi >= axis[0] && phi <= axis[n - 1]) {
        int k;
        locate(axis, n, phi, &k, t);
        *p0 = k;
        *p1 = k + 1;
        return;
    }
    double start = axis[n - 1], end = axis[0] + two_pi;
    double x = phi < axis[0] ? phi + two_pi : phi;
    double width = end - start;
    *p0 = n - 1;
    *p1 = 0;
    *t = width > 0.0 ? sunlit__clamp((x - start) / width, 0.0, 1.0) : 0.0;
}

void sunlit__brdf_lookup_slice(const sunlit_brdf *b, int is, double theta, double phi,
                               double rgb[3])
{
    int p0, p1;
    double tp;
    locate_phi(b, phi, &p0, &p1, &tp);
    const double *theta_axis = b->axis[1];
    int nt = b->n[1];
    const double *pole = b->pole + (size_t)is * 3;

    /* The theta interval and its two rows; a row at theta = 0 (or the virtual
     * row at 0 below a first node > 0) is the pole: one value for all phi. */
    double lower[3], upper[3], t;
    if (theta < theta_axis[0]) {
        t = theta_axis[0] > 0.0 ? theta / theta_axis[0] : 1.0;
        for (int c = 0; c < 3; ++c)
            lower[c] = pole[c];
        const double *a = b->value + sunlit__brdf_index(b, is, 0, p0);
        const double *c1 = b->value + sunlit__brdf_index(b, is, 0, p1);
        for (int c = 0; c < 3; ++c)
            upper[c] = a[c] + tp * (c1[c] - a[c]);
    } else {
        int k;
        locate(theta_axis, nt, theta, &k, &t);
        const double *a0 = b->value + sunlit__brdf_index(b, is, k, p0);
        const double *a1 = b->value + sunlit__brdf_index(b, is, k, p1);
        const double *b0 = b->value + sunlit__brdf_index(b, is, k + 1, p0);
        const double *b1 = b->value + sunlit__brdf_index(b, is, k + 1, p1);
        int lower_is_pole = k == 0 && theta_axis[0] <= 0.0;
        for (int c = 0; c < 3; ++c) {
            lower[c] = lower_is_pole ? pole[c] : a0[c] + tp * (a1[c] - a0[c]);
            upper[c] = b0[c] + tp * (b1[c] - b0[c]);
        }
    }
    for (int c = 0; c < 3; ++c)
        rgb[c] = lower[c] + t * (upper[c] - lower[c]);
}

void sunlit__brdf_lookup(const sunlit_brdf *b, double sigma, double theta, double phi,
                         double rgb[3])
{
    if (b->n[0] == 1) {
        sunlit__brdf_lookup_slice(b, 0, theta, phi, rgb);
        return;
    }
    int k;
    double t;
    locate(b->axis[0], b->n[0], sigma, &k, &t);
    double v0[3], v1[3];
    sunlit__brdf_lookup_slice(b, k, theta, phi, v0);
    if (t <= 0.0) {
        for (int c = 0; c < 3; ++c)
            rgb[c] = v0[c];
        return;
    }
    sunlit__brdf_lookup_slice(b, k + 1, theta, phi, v1);
    for (int c = 0; c < 3; ++c)
        rgb[c] = v0[c] + t * (v1[c] - v0[c]);
}

void sunlit_brdf_evaluate(const sunlit_brdf *brdf, const double wi[3], const double wo[3],
                          double rgb[3])
{
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    if (!brdf || !(wi[2] > 0.0) || !(wo[2] > 0.0))
        return;
    double sigma, theta, phi;
    sunlit__brdf_to_angles(wi, wo, &sigma, &theta, &phi);
    sunlit__brdf_lookup(brdf, sigma, theta, phi, rgb);
}

void sunlit_brdf_evaluate_angles(const sunlit_brdf *brdf, double sigma_deg, double theta_deg,
                                 double phi_deg, double rgb[3])
{
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    if (!brdf)
        return;
    double sigma = sunlit__clamp(sigma_deg, 0.0, 90.0) * SUNLIT__DEG;
    double theta = sunlit__clamp(theta_deg, 0.0, 180.0) * SUNLIT__DEG;
    double phi = phi_deg * SUNLIT__DEG;
    if (!(sigma < SUNLIT__PI / 2.0))
        return;
    if (!(sunlit__brdf_cos_out(cos(sigma), sin(sigma), theta, phi) > 0.0))
        return;
    sunlit__brdf_lookup(brdf, sigma, theta, phi, rgb);
}
