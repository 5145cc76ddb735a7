/*
 * merl.c — the MERL BRDF database's binary format (Matusik, Pfister, Brand,
 * McMillan 2003, "A data-driven reflectance model"), resampled into a table.
 *
 * Layout: three little-endian int32 sizes (n_theta_h, n_theta_d, n_phi_d;
 * 90, 90, 180 in the published files), then 3 blocks (R, G, B) of
 * n = n_theta_h * n_theta_d * n_phi_d little-endian IEEE doubles, phi_d
 * fastest, then theta_d, then theta_h. Stored values times the channel scale
 * (1/1500, 1.15/1500, 1.66/1500) are f_r in 1/sr.
 *
 * Parametrisation: Rusinkiewicz 1998, "A new change of variables for
 * efficient BRDF representation": the half vector h = (w_i + w_o)/|..| with
 * polar angle theta_h and azimuth phi_h; the difference vector d = w_i
 * rotated by -phi_h about n and by -theta_h about the binormal, with polar
 * angle theta_d and azimuth phi_d. Sample positions, as MERL's own lookup
 * code and libbsdf place them:
 *   theta_h index i: theta_h = (i / n_theta_h)^2 * 90 degrees (the square-root
 *                    mapping crowds samples near the specular peak),
 *   theta_d index j: theta_d = j / n_theta_d * 90 degrees,
 *   phi_d index k:   phi_d = k / n_phi_d * 180 degrees, over [0, 180) because
 *                    reciprocity makes phi_d and phi_d + 180 equal.
 * The reader interpolates this grid linearly (phi_d periodic) rather than
 * taking MERL's nearest sample, so the resampled table is continuous.
 */
#include "brdf.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SUNLIT__MERL_MAX_SIZE 1024

typedef struct merl {
    int n[3]; /* theta_h, theta_d, phi_d */
    double *value; /* 3 * count: f_r with the channel scale applied */
    size_t count;
} merl;

static double read_le_double(const unsigned char *p)
{
    uint64_t bits = 0;
    for (int k = 7; k >= 0; --k)
        bits = (bits << 8) | p[k];
    double v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

static int32_t read_le_int32(const unsigned char *p)
{
    uint32_t bits = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
                    ((uint32_t)p[3] << 24);
    int32_t v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

static sunlit_status read_merl(const char *path, merl *m, size_t *negatives)
{
    FILE *file = NULL;
    sunlit_status status = sunlit__open_input(path, "a MERL file", &file);
    if (status != SUNLIT_OK)
        return status;
    unsigned char head[12];
    if (fread(head, 1, sizeof head, file) != sizeof head) {
        fclose(file);
        return sunlit__fail(SUNLIT_ERROR_FORMAT,
                            "%s: offset 0: truncated: expected a 12-byte header of three int32 "
                            "sizes",
                            path);
    }
    for (int a = 0; a < 3; ++a) {
        int32_t v = read_le_int32(head + 4 * a);
        if (v < 1 || v > SUNLIT__MERL_MAX_SIZE) {
            fclose(file);
            return sunlit__fail(SUNLIT_ERROR_FORMAT,
                                "%s: offset %d: size %d of axis %d, expected 1 to %d (90, 90, "
                                "180 in MERL's files)",
                                path, 4 * a, (int)v, a, SUNLIT__MERL_MAX_SIZE);
        }
        m->n[a] = (int)v;
    }
    m->count = (size_t)m->n[0] * m->n[1] * m->n[2];
    /* Check the file's length against the sizes before allocating. */
    long length = -1;
    if (fseek(file, 0, SEEK_END) == 0)
        length = ftell(file);
    if (length < 0 || fseek(file, 12, SEEK_SET) != 0) {
        fclose(file);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot find the file's size", path);
    }
    unsigned long long expected = 12ull + 3ull * 8ull * m->count;
    if ((unsigned long long)length != expected) {
        fclose(file);
        return sunlit__fail(SUNLIT_ERROR_FORMAT,
                            "%s: the file has %ld bytes, but sizes %d x %d x %d need %llu "
                            "(12 + 3 x 8 x %zu)%s",
                            path, length, m->n[0], m->n[1], m->n[2], expected, m->count,
                            (unsigned long long)length < expected ? ": truncated" : "");
    }
    m->value = sunlit__alloc_array(m->count * 3, sizeof(double), "MERL samples");
    unsigned char *raw = sunlit__alloc_array(m->count, 8, "MERL block");
    if (!m->value || !raw) {
        free(raw);
        free(m->value);
        m->value = NULL;
        fclose(file);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    /* Matusik et al.'s channel scales, making stored values f_r in 1/sr. */
    static const double scale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};
    *negatives = 0;
    for (int c = 0; c < 3 && status == SUNLIT_OK; ++c) {
        if (fread(raw, 8, m->count, file) != m->count) {
            status = sunlit__fail(SUNLIT_ERROR_IO, "%s: read error in channel %d", path, c);
            break;
        }
        for (size_t k = 0; k < m->count; ++k) {
            double v = read_le_double(raw + 8 * k);
            if (!isfinite(v) || v * scale[c] > SUNLIT_BRDF_MAX_VALUE) {
                status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                      "%s: offset %llu: sample %zu of channel %d is %g, expected "
                                      "a finite number of at most SUNLIT_BRDF_MAX_VALUE",
                                      path, 12ull + 8ull * ((unsigned long long)c * m->count + k),
                                      k, c, v);
                break;
            }
            if (v < 0.0) {
                ++*negatives;
                v = 0.0;
            }
            m->value[k * 3 + c] = v * scale[c];
        }
    }
    free(raw);
    fclose(file);
    if (status != SUNLIT_OK) {
        free(m->value);
        m->value = NULL;
    }
    return status;
}

/* Rotate v about a unit axis by angle (Rodrigues' formula). */
static void rotate(const double v[3], const double axis[3], double angle, double out[3])
{
    double c = cos(angle), s = sin(angle);
    double dot = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
    double cross[3] = {axis[1] * v[2] - axis[2] * v[1], axis[2] * v[0] - axis[0] * v[2],
                       axis[0] * v[1] - axis[1] * v[0]};
    for (int k = 0; k < 3; ++k)
        out[k] = v[k] * c + axis[k] * dot * (1.0 - c) + cross[k] * s;
}

/* Linear interpolation position on an axis of n samples, clamped. */
static void clamp_position(double x, int n, int *k, double *t)
{
    if (n == 1 || x <= 0.0) {
        *k = 0;
        *t = 0.0;
        return;
    }
    if (x >= n - 1) {
        *k = n - 2;
        *t = 1.0;
        return;
    }
    *k = (int)x;
    *t = x - *k;
}

/* f_r (RGB) at unit w_i, w_o above the surface. */
static void merl_lookup(const merl *m, const double wi[3], const double wo[3], double rgb[3])
{
    double h[3] = {wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]};
    double len = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    if (!(len > 0.0))
        return;
    for (int k = 0; k < 3; ++k)
        h[k] /= len;
    double theta_h = acos(sunlit__clamp(h[2], -1.0, 1.0));
    double phi_h = atan2(h[1], h[0]);
    static const double normal[3] = {0, 0, 1}, binormal[3] = {0, 1, 0};
    double tmp[3], d[3];
    rotate(wi, normal, -phi_h, tmp);
    rotate(tmp, binormal, -theta_h, d);
    double theta_d = acos(sunlit__clamp(d[2], -1.0, 1.0));
    double phi_d = atan2(d[1], d[0]);
    if (phi_d < 0.0)
        phi_d += SUNLIT__PI;

    double xh = sqrt(fmax(0.0, theta_h / (SUNLIT__PI / 2.0))) * m->n[0];
    double xd = theta_d / (SUNLIT__PI / 2.0) * m->n[1];
    double xp = phi_d / SUNLIT__PI * m->n[2];
    int ih, id;
    double th, td;
    clamp_position(xh, m->n[0], &ih, &th);
    clamp_position(xd, m->n[1], &id, &td);
    int ip0 = (int)floor(xp);
    double tp = xp - ip0;
    ip0 %= m->n[2];
    if (ip0 < 0)
        ip0 += m->n[2];
    int ip1 = (ip0 + 1) % m->n[2];
    for (int a = 0; a < 2; ++a) {
        int ja = ih + a < m->n[0] ? ih + a : m->n[0] - 1;
        double wa = a ? th : 1.0 - th;
        if (wa == 0.0)
            continue;
        for (int b = 0; b < 2; ++b) {
            int jb = id + b < m->n[1] ? id + b : m->n[1] - 1;
            double wb = b ? td : 1.0 - td;
            if (wb == 0.0)
                continue;
            for (int c = 0; c < 2; ++c) {
                int jc = c ? ip1 : ip0;
                double w = wa * wb * (c ? tp : 1.0 - tp);
                if (w == 0.0)
                    continue;
                size_t index = ((size_t)ja * m->n[1] + jb) * m->n[2] + jc;
                for (int ch = 0; ch < 3; ++ch)
                    rgb[ch] += w * m->value[index * 3 + ch];
            }
        }
    }
}

sunlit_status sunlit_brdf_load_merl(const char *path, int n_sigma, int n_theta, int n_phi,
                                    sunlit_brdf **out)
{
    if (!path || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_load_merl: NULL argument");
    if (n_sigma < 2 || n_theta < 2 || n_phi < 2 || n_sigma > 1024 || n_theta > 1024 ||
        n_phi > 1024)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_load_merl: %d x %d x %d nodes, expected 2 to 1024 per "
                            "axis",
                            n_sigma, n_theta, n_phi);
    merl m;
    memset(&m, 0, sizeof m);
    size_t negatives = 0;
    sunlit_status status = read_merl(path, &m, &negatives);
    if (status != SUNLIT_OK)
        return status;
    double sigma[1024], theta[1024], phi[1024];
    sunlit_brdf *b = NULL;
    status = sunlit_brdf_default_axes(n_sigma, n_theta, n_phi, sigma, theta, phi);
    if (status == SUNLIT_OK)
        status = sunlit_brdf_create(n_sigma, sigma, n_theta, theta, n_phi, phi, &b);
    if (status == SUNLIT_OK) {
        double lift = sunlit__brdf_node_lift(b);
        for (int is = 0; is < b->n[0]; ++is)
            for (int it = 0; it < b->n[1]; ++it)
                for (int ip = 0; ip < b->n[2]; ++ip) {
                    double wi[3], wo[3], f[3];
                    sunlit__brdf_node_directions(b->axis[0][is], b->axis[1][it],
                                                 b->axis[2][ip], lift, wi, wo);
                    merl_lookup(&m, wi, wo, f);
                    double *v = b->value + sunlit__brdf_index(b, is, it, ip);
                    for (int c = 0; c < 3; ++c)
                        v[c] = SUNLIT__PI * f[c];
                }
        status = sunlit_brdf_prepare(b);
    }
    free(m.value);
    if (status != SUNLIT_OK) {
        sunlit_brdf_destroy(b);
        return status;
    }
    *out = b;
    return SUNLIT_OK;
}
