/*
 * ddr.c — Integra's DDR text format: reader and writer.
 *
 * The format (as read by libbsdf's DdrReader and written by its DdrWriter):
 * a header of keywords, then one data block per channel.
 *   ;; comment to the end of the line (any ';' starts one)
 *   Source Measured|Generated|Edited|Morphed
 *   TypeSym ASymmetrical | PlaneSymmetrical | ASymmetrical 4D | ...
 *   TypeColorModel RGB | BW | spectral N
 *   TypeData Luminance|Intensity Absolute|Relative
 *   psi N  a1 .. aN        incidence azimuths (isotropic data: absent or 1)
 *   sigma N  a1 .. aN      incidence angles, degrees
 *   phi N  a1 .. aN        rotation about the mirror direction, degrees
 *   theta N  a1 .. aN      angle from the mirror direction, degrees
 *   then per channel: red|gre|blu (also green|blue) | bw | wl LAMBDA_NM,
 *   optionally "kbdf" and n_sigma * n_psi scale factors, then "def",
 *   the values with theta fastest, then phi, sigma, psi, and "enddef".
 * Luminance values are pi * BRDF; Intensity values are BRDF * cos(theta_o)
 * (radiant intensity per unit irradiance, as libbsdf reads them), so
 * pi f_r = pi v / cos(theta_o). Absolute data is scaled by the kbdf factor
 * of its sigma. Keywords are matched without regard to case.
 *
 * Every error names the file, the line and what was expected; counts are
 * checked against limits before anything is allocated.
 */
#include "brdf.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* A DDR file larger than this is refused before reading: 64^3 RGB nodes at
 * 12 characters are 10 MB; 1 GiB leaves room for any real measurement. */
#define SUNLIT__DDR_MAX_BYTES ((long)1 << 30)
#define SUNLIT__DDR_MAX_AXIS 4096
#define SUNLIT__DDR_MAX_WAVELENGTHS 512

typedef struct lexer {
    const char *path;
    const char *text;
    size_t size, pos;
    int line;
    char token[128];
    int token_line;
    int token_truncated; /* the token was longer than token[] holds */
} lexer;

/* Next whitespace-separated token, comments skipped: 1, or 0 at the end. */
static int next_token(lexer *lx)
{
    for (;;) {
        while (lx->pos < lx->size) {
            char c = lx->text[lx->pos];
            if (c == '\n') {
                ++lx->line;
                ++lx->pos;
            } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
                ++lx->pos;
            } else {
                break;
            }
        }
        if (lx->pos >= lx->size)
            return 0;
        if (lx->text[lx->pos] == ';') {
            while (lx->pos < lx->size && lx->text[lx->pos] != '\n')
                ++lx->pos;
            continue;
        }
        break;
    }
    size_t n = 0;
    lx->token_line = lx->line;
    lx->token_truncated = 0;
    while (lx->pos < lx->size) {
        char c = lx->text[lx->pos];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v' ||
            c == ';')
            break;
        if (n + 1 < sizeof lx->token)
            lx->token[n++] = c;
        else
            lx->token_truncated = 1;
        ++lx->pos;
    }
    lx->token[n] = '\0';
    return 1;
}

static int is(const lexer *lx, const char *word)
{
    return strcasecmp(lx->token, word) == 0;
}

static sunlit_status unexpected_end(const lexer *lx, const char *what)
{
    return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: line %d: the file ends where %s was expected",
                        lx->path, lx->line, what);
}

/* The next token as a finite number. */
static sunlit_status read_number(lexer *lx, const char *what, double *out)
{
    if (!next_token(lx))
        return unexpected_end(lx, what);
    char *end = NULL;
    errno = 0;
    double v = strtod(lx->token, &end);
    /* Underflow (ERANGE with a tiny result) is a valid 0; overflow is not. */
    if (lx->token_truncated || end == lx->token || *end != '\0' || !isfinite(v) ||
        (errno == ERANGE && fabs(v) > 1.0))
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: line %d: expected %s, found '%s'",
                            lx->path, lx->token_line, what, lx->token);
    *out = v;
    return SUNLIT_OK;
}

static sunlit_status read_count(lexer *lx, const char *keyword, int limit, int *out)
{
    double v = 0.0;
    sunlit_status status = read_number(lx, "a count", &v);
    if (status != SUNLIT_OK)
        return status;
    if (v != floor(v) || v < 1 || v > limit)
        return sunlit__fail(SUNLIT_ERROR_FORMAT,
                            "%s: line %d: '%s' count %s, expected a whole number from 1 to %d",
                            lx->path, lx->token_line, keyword, lx->token, limit);
    *out = (int)v;
    return SUNLIT_OK;
}

/* "keyword N a1..aN": angles in degrees within [0, upper], increasing. */
static sunlit_status read_axis(lexer *lx, const char *keyword, double upper, double **out,
                               int *count)
{
    if (*out)
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: line %d: '%s' given twice", lx->path,
                            lx->token_line, keyword);
    int n = 0;
    sunlit_status status = read_count(lx, keyword, SUNLIT__DDR_MAX_AXIS, &n);
    if (status != SUNLIT_OK)
        return status;
    double *values = sunlit__alloc_array((size_t)n, sizeof(double), "DDR axis");
    if (!values)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int k = 0; k < n; ++k) {
        status = read_number(lx, "an angle in degrees", &values[k]);
        if (status == SUNLIT_OK && (values[k] < 0.0 || values[k] > upper))
            status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                  "%s: line %d: %s angle %d is %g, expected within [0, %g]",
                                  lx->path, lx->token_line, keyword, k + 1, values[k], upper);
        if (status == SUNLIT_OK && k > 0 && !(values[k] > values[k - 1]))
            status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                  "%s: line %d: %s angles must increase, but %g follows %g",
                                  lx->path, lx->token_line, keyword, values[k], values[k - 1]);
        if (status != SUNLIT_OK) {
            free(values);
            return status;
        }
    }
    *out = values;
    *count = n;
    return SUNLIT_OK;
}

static int channel_of(const lexer *lx)
{
    if (is(lx, "red"))
        return 0;
    if (is(lx, "gre") || is(lx, "green"))
        return 1;
    if (is(lx, "blu") || is(lx, "blue"))
        return 2;
    if (is(lx, "bw"))
        return 3;
    if (is(lx, "wl"))
        return 4;
    return -1;
}

static sunlit_status read_file(const char *path, char **text, size_t *size)
{
    FILE *file = NULL;
    sunlit_status status = sunlit__open_input(path, "a DDR file", &file);
    if (status != SUNLIT_OK)
        return status;
    long length = -1;
    if (fseek(file, 0, SEEK_END) == 0)
        length = ftell(file);
    if (length < 0 || fseek(file, 0, SEEK_SET) != 0) {
        fclose(file);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot find the file's size", path);
    }
    if (length > SUNLIT__DDR_MAX_BYTES) {
        fclose(file);
        return sunlit__fail(SUNLIT_ERROR_FORMAT,
                            "%s: %ld bytes is larger than any DDR file this reader accepts "
                            "(%ld)",
                            path, length, SUNLIT__DDR_MAX_BYTES);
    }
    char *buffer = sunlit__alloc_array((size_t)length + 1, 1, "DDR file");
    if (!buffer) {
        fclose(file);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    size_t got = fread(buffer, 1, (size_t)length, file);
    int failed = ferror(file);
    fclose(file);
    if (failed || got != (size_t)length) {
        free(buffer);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: read error", path);
    }
    buffer[got] = '\0';
    *text = buffer;
    *size = got;
    return SUNLIT_OK;
}

typedef struct header {
    int color_model; /* 0 rgb, 1 bw, 2 spectral */
    int wavelengths; /* channels in the file */
    int plane_symmetric;
    int intensity;
    double *sigma, *phi, *theta;
    int n_sigma, n_phi, n_theta, n_psi;
} header;

static sunlit_status parse_header(lexer *lx, header *h)
{
    sunlit_status status = SUNLIT_OK;
    h->color_model = 0;
    h->wavelengths = 3;
    h->n_psi = 1;
    int have_token = next_token(lx);
    while (have_token && status == SUNLIT_OK) {
        if (channel_of(lx) >= 0)
            return SUNLIT_OK; /* the first data block: the header is done */
        int line = lx->token_line;
        if (is(lx, "Source")) {
            if (!next_token(lx))
                return unexpected_end(lx, "a source type");
        } else if (is(lx, "TypeSym")) {
            if (!next_token(lx))
                return unexpected_end(lx, "a symmetry type");
            if (is(lx, "PlaneSymmetrical")) {
                h->plane_symmetric = 1;
            } else if (is(lx, "ASymmetrical")) {
                h->plane_symmetric = 0;
                size_t saved_pos = lx->pos;
                int saved_line = lx->line;
                if (next_token(lx) && is(lx, "4D"))
                    return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                                        "%s: line %d: anisotropic data (TypeSym ASymmetrical "
                                        "4D) is not supported: tables are isotropic",
                                        lx->path, line);
                lx->pos = saved_pos;
                lx->line = saved_line;
            } else if (is(lx, "AxiSymmetrical") || is(lx, "DirSymmetrical")) {
                return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                                    "%s: line %d: TypeSym %s is not supported (only "
                                    "ASymmetrical and PlaneSymmetrical)",
                                    lx->path, line, lx->token);
            } else {
                return sunlit__fail(SUNLIT_ERROR_FORMAT,
                                    "%s: line %d: unknown TypeSym '%s', expected ASymmetrical "
                                    "or PlaneSymmetrical",
                                    lx->path, line, lx->token);
            }
        } else if (is(lx, "TypeColorModel")) {
            if (!next_token(lx))
                return unexpected_end(lx, "a colour model");
            if (is(lx, "rgb")) {
                h->color_model = 0;
                h->wavelengths = 3;
            } else if (is(lx, "bw")) {
                h->color_model = 1;
                h->wavelengths = 1;
            } else if (is(lx, "spectral")) {
                h->color_model = 2;
                status = read_count(lx, "spectral", SUNLIT__DDR_MAX_WAVELENGTHS, &h->wavelengths);
            } else {
                return sunlit__fail(SUNLIT_ERROR_FORMAT,
                                    "%s: line %d: unknown TypeColorModel '%s', expected RGB, BW "
                                    "or spectral N",
                                    lx->path, line, lx->token);
            }
        } else if (is(lx, "TypeData")) {
            if (!next_token(lx))
                return unexpected_end(lx, "Luminance or Intensity");
            if (is(lx, "Luminance"))
                h->intensity = 0;
            else if (is(lx, "Intensity"))
                h->intensity = 1;
            else
                return sunlit__fail(SUNLIT_ERROR_FORMAT,
                                    "%s: line %d: unknown TypeData '%s', expected Luminance or "
                                    "Intensity",
                                    lx->path, line, lx->token);
            if (!next_token(lx))
                return unexpected_end(lx, "Absolute or Relative");
            if (is(lx, "Relative"))
                return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                                    "%s: line %d: Relative data (normalised to kbdf "
                                    "reflectances) is not supported; only Absolute",
                                    lx->path, line);
            if (!is(lx, "Absolute"))
                return sunlit__fail(SUNLIT_ERROR_FORMAT,
                                    "%s: line %d: expected Absolute or Relative, found '%s'",
                                    lx->path, lx->token_line, lx->token);
        } else if (is(lx, "psi")) {
            double *psi = NULL;
            int n = 0;
            status = read_axis(lx, "psi", 360.0, &psi, &n);
            free(psi);
            if (status == SUNLIT_OK && n != 1)
                return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                                    "%s: line %d: %d incidence azimuths (psi): anisotropic "
                                    "data is not supported, expected 1",
                                    lx->path, line, n);
        } else if (is(lx, "sigma")) {
            status = read_axis(lx, "sigma", 90.0, &h->sigma, &h->n_sigma);
        } else if (is(lx, "sigmaT")) {
            return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                                "%s: line %d: sigmaT (shifted specular directions) is not "
                                "supported",
                                lx->path, line);
        } else if (is(lx, "phi")) {
            status = read_axis(lx, "phi", 360.0, &h->phi, &h->n_phi);
        } else if (is(lx, "theta")) {
            status = read_axis(lx, "theta", 180.0, &h->theta, &h->n_theta);
        } else {
            return sunlit__fail(SUNLIT_ERROR_FORMAT,
                                "%s: line %d: unknown keyword '%s' in the header (expected "
                                "Source, TypeSym, TypeColorModel, TypeData, psi, sigma, phi, "
                                "theta or a data block)",
                                lx->path, line, lx->token);
        }
        if (status == SUNLIT_OK)
            have_token = next_token(lx);
    }
    if (status != SUNLIT_OK)
        return status;
    return unexpected_end(lx, "a data block (red, gre, blu, bw or wl)");
}

sunlit_status sunlit_brdf_load_ddr(const char *path, sunlit_brdf **out)
{
    if (!path || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_load_ddr: NULL argument");
    char *text = NULL;
    size_t size = 0;
    sunlit_status status = read_file(path, &text, &size);
    if (status != SUNLIT_OK)
        return status;
    lexer lx = {path, text, size, 0, 1, {0}, 1, 0};
    header h;
    memset(&h, 0, sizeof h);
    double *channels = NULL, *wavelength = NULL, *kbdf = NULL;
    int *filled = NULL;
    sunlit_brdf *b = NULL;

    status = parse_header(&lx, &h);
    if (status == SUNLIT_OK && (!h.sigma || !h.phi || !h.theta))
        status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                              "%s: line %d: the header lacks the %s axis before the data", path,
                              lx.token_line, !h.sigma ? "sigma" : !h.phi ? "phi" : "theta");
    if (status == SUNLIT_OK && h.n_theta < 2)
        status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                              "%s: the theta axis has 1 value, expected at least 2", path);
    if (status == SUNLIT_OK && h.plane_symmetric && h.phi[h.n_phi - 1] > 180.0)
        status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                              "%s: PlaneSymmetrical data must have phi within [0, 180], but it "
                              "reaches %g",
                              path, h.phi[h.n_phi - 1]);
    size_t nodes = (size_t)h.n_sigma * h.n_theta * h.n_phi;
    if (status == SUNLIT_OK && nodes > ((size_t)1 << 26))
        status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                              "%s: %d x %d x %d nodes exceed the limit of 2^26", path, h.n_sigma,
                              h.n_theta, h.n_phi);
    if (status == SUNLIT_OK) {
        channels = sunlit__alloc_array(nodes * (size_t)h.wavelengths, sizeof(double),
                                       "DDR values");
        wavelength = sunlit__alloc_array((size_t)h.wavelengths, sizeof(double), "DDR wavelengths");
        kbdf = sunlit__alloc_array((size_t)h.n_sigma, sizeof(double), "DDR kbdf");
        filled = sunlit__calloc_array((size_t)h.wavelengths, sizeof(int), "DDR channels");
        if (!channels || !wavelength || !kbdf || !filled)
            status = SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    /* Data blocks; the current token is the first block's keyword. */
    int block = 0;
    while (status == SUNLIT_OK) {
        int kind = channel_of(&lx);
        int line = lx.token_line;
        int slot;
        if (kind < 0) {
            status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                  "%s: line %d: expected a data block (red, gre, blu, bw or wl), "
                                  "found '%s'",
                                  path, line, lx.token);
            break;
        }
        if (h.color_model == 0 && kind <= 2) {
            slot = kind;
        } else if (h.color_model == 1 && kind == 3) {
            slot = 0;
        } else if (h.color_model == 2 && kind == 4) {
            slot = block;
            if (slot >= h.wavelengths) {
                status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                      "%s: line %d: more wl blocks than the %d wavelengths the "
                                      "header declares",
                                      path, line, h.wavelengths);
                break;
            }
            status = read_number(&lx, "a wavelength in nm", &wavelength[slot]);
            if (status != SUNLIT_OK)
                break;
            if (wavelength[slot] < 200.0 || wavelength[slot] > 2000.0 ||
                (slot > 0 && !(wavelength[slot] > wavelength[slot - 1]))) {
                status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                      "%s: line %d: wavelength %g nm, expected increasing "
                                      "values within [200, 2000]",
                                      path, lx.token_line, wavelength[slot]);
                break;
            }
        } else {
            status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                  "%s: line %d: data block '%s' does not match the colour model "
                                  "(%s)",
                                  path, line, lx.token,
                                  h.color_model == 0 ? "RGB: red, gre, blu"
                                  : h.color_model == 1 ? "BW: bw"
                                                       : "spectral: wl");
            break;
        }
        if (filled[slot]) {
            status = sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: line %d: channel '%s' given twice",
                                  path, line, lx.token);
            break;
        }
        for (int k = 0; k < h.n_sigma; ++k)
            kbdf[k] = 1.0;
        if (!next_token(&lx)) {
            status = unexpected_end(&lx, "kbdf or def");
            break;
        }
        if (is(&lx, "kbdf")) {
            for (int k = 0; k < h.n_sigma && status == SUNLIT_OK; ++k) {
                status = read_number(&lx, "a kbdf factor", &kbdf[k]);
                if (status == SUNLIT_OK && kbdf[k] < 0.0)
                    status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                          "%s: line %d: kbdf factor %g is negative", path,
                                          lx.token_line, kbdf[k]);
            }
            if (status != SUNLIT_OK)
                break;
            if (!next_token(&lx)) {
                status = unexpected_end(&lx, "def");
                break;
            }
        }
        if (!is(&lx, "def")) {
            status = sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: line %d: expected 'def', found '%s'",
                                  path, lx.token_line, lx.token);
            break;
        }
        double *dst = channels + (size_t)slot * nodes;
        /* File order: sigma, phi, theta (theta fastest); the table's is
         * sigma, theta, phi. */
        for (int is_ = 0; is_ < h.n_sigma && status == SUNLIT_OK; ++is_) {
            double sigma = h.sigma[is_] * SUNLIT__DEG;
            for (int ip = 0; ip < h.n_phi && status == SUNLIT_OK; ++ip)
                for (int it = 0; it < h.n_theta; ++it) {
                    double v = 0.0;
                    status = read_number(&lx, "a BRDF value", &v);
                    if (status != SUNLIT_OK)
                        break;
                    if (v < 0.0) {
                        status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                              "%s: line %d: negative BRDF value %g (sigma %g, "
                                              "phi %g, theta %g)",
                                              path, lx.token_line, v, h.sigma[is_], h.phi[ip],
                                              h.theta[it]);
                        break;
                    }
                    v *= kbdf[is_];
                    if (h.intensity) {
                        /* Intensity per unit irradiance = f_r cos(theta_o). */
                        double c = sunlit__brdf_cos_out(cos(sigma), sin(sigma),
                                                        h.theta[it] * SUNLIT__DEG,
                                                        h.phi[ip] * SUNLIT__DEG);
                        v = c > 1e-6 ? SUNLIT__PI * v / c : 0.0;
                    }
                    /* After the kbdf factor and the cosine, which may take
                     * a finite value past DBL_MAX. */
                    if (!(v <= SUNLIT_BRDF_MAX_VALUE)) {
                        status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                              "%s: line %d: BRDF value %g (sigma %g, phi %g, "
                                              "theta %g, with its factors) exceeds %g",
                                              path, lx.token_line, v, h.sigma[is_], h.phi[ip],
                                              h.theta[it], SUNLIT_BRDF_MAX_VALUE);
                        break;
                    }
                    dst[((size_t)is_ * h.n_theta + it) * h.n_phi + ip] = v;
                }
        }
        if (status != SUNLIT_OK)
            break;
        if (!next_token(&lx)) {
            status = unexpected_end(&lx, "enddef");
            break;
        }
        if (!is(&lx, "enddef")) {
            status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                  "%s: line %d: expected 'enddef' after %d x %d x %d values, "
                                  "found '%s' (wrong counts?)",
                                  path, lx.token_line, h.n_sigma, h.n_phi, h.n_theta, lx.token);
            break;
        }
        filled[slot] = 1;
        ++block;
        if (!next_token(&lx))
            break;
    }
    if (status == SUNLIT_OK)
        for (int k = 0; k < h.wavelengths; ++k)
            if (!filled[k]) {
                status = sunlit__fail(SUNLIT_ERROR_FORMAT,
                                      "%s: the file ends with %s channel missing", path,
                                      h.color_model == 0 ? (k == 0 ? "the red" : k == 1 ? "the gre" : "the blu")
                                                         : "a");
                break;
            }
    if (status == SUNLIT_OK) {
        int n[3] = {h.n_sigma, h.n_theta, h.n_phi};
        double *rad[3] = {h.sigma, h.theta, h.phi};
        for (int a = 0; a < 3; ++a)
            for (int k = 0; k < n[a]; ++k)
                rad[a][k] *= SUNLIT__DEG;
        const double *const axes[3] = {rad[0], rad[1], rad[2]};
        status = sunlit__brdf_new(n, axes, path, &b);
    }
    if (status == SUNLIT_OK) {
        double *weights = NULL;
        if (h.color_model == 2) {
            weights = sunlit__alloc_array((size_t)h.wavelengths * 3, sizeof(double),
                                          "spectral weights");
            if (!weights)
                status = SUNLIT_ERROR_OUT_OF_MEMORY;
            else
                sunlit__spectrum_rgb_weights(wavelength, h.wavelengths, weights);
        }
        for (size_t k = 0; k < nodes && status == SUNLIT_OK; ++k) {
            double *v = b->value + k * 3;
            if (h.color_model == 0) {
                for (int c = 0; c < 3; ++c)
                    v[c] = channels[(size_t)c * nodes + k];
            } else if (h.color_model == 1) {
                v[0] = v[1] = v[2] = channels[k];
            } else {
                for (int c = 0; c < 3; ++c) {
                    double sum = 0.0;
                    for (int w = 0; w < h.wavelengths; ++w)
                        sum += channels[(size_t)w * nodes + k] * weights[w * 3 + c];
                    v[c] = fmax(0.0, sum);
                }
            }
        }
        free(weights);
        if (status == SUNLIT_OK)
            status = sunlit_brdf_prepare(b);
    }
    free(text);
    free(h.sigma);
    free(h.phi);
    free(h.theta);
    free(channels);
    free(wavelength);
    free(kbdf);
    free(filled);
    if (status != SUNLIT_OK) {
        sunlit_brdf_destroy(b);
        return status;
    }
    *out = b;
    return SUNLIT_OK;
}

sunlit_status sunlit_brdf_save_ddr(const sunlit_brdf *brdf, const char *path)
{
    if (!brdf || !path)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_save_ddr: NULL argument");
    char temporary[4096];
    sunlit_status status = sunlit__temporary_path(path, temporary, sizeof temporary);
    if (status != SUNLIT_OK)
        return status;
    FILE *file = fopen(temporary, "w");
    if (!file)
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot create: %s", path, strerror(errno));
    const int ns = brdf->n[0], nt = brdf->n[1], np = brdf->n[2];
    fprintf(file, ";; Tabular BRDF written by Sunlit %s: values are pi * BRDF in Integra's\n"
                  ";; specular coordinates (sigma, phi, theta in degrees).\n",
            sunlit_version_string());
    fprintf(file, "Source Generated\n");
    fprintf(file, "TypeSym %s\n", brdf->phi_mirrored ? "PlaneSymmetrical" : "ASymmetrical");
    fprintf(file, "TypeColorModel RGB\nTypeData Luminance Absolute\n");
    static const char *const axis_keywords[3] = {"sigma", "theta", "phi"};
    static const int order[3] = {0, 2, 1}; /* sigma, phi, theta */
    for (int o = 0; o < 3; ++o) {
        int a = order[o];
        fprintf(file, "%s %d\n", axis_keywords[a], brdf->n[a]);
        for (int k = 0; k < brdf->n[a]; ++k)
            fprintf(file, "%s%.12g", (k % 10 == 0) ? (k ? "\n " : " ") : " ",
                    brdf->axis[a][k] / SUNLIT__DEG);
        fprintf(file, "\n");
    }
    static const char *const channel_keywords[3] = {"red", "gre", "blu"};
    for (int c = 0; c < 3; ++c) {
        fprintf(file, "%s\n kbdf\n", channel_keywords[c]);
        for (int is_ = 0; is_ < ns; ++is_)
            fprintf(file, " 1");
        fprintf(file, "\n def\n");
        for (int is_ = 0; is_ < ns; ++is_) {
            fprintf(file, ";; sigma = %.12g\n", brdf->axis[0][is_] / SUNLIT__DEG);
            for (int ip = 0; ip < np; ++ip) {
                for (int it = 0; it < nt; ++it)
                    fprintf(file, " %.9g", brdf->value[sunlit__brdf_index(brdf, is_, it, ip) + c]);
                fprintf(file, "\n");
            }
        }
        fprintf(file, " enddef\n");
    }
    int failed = ferror(file);
    failed |= fclose(file) != 0;
    if (failed) {
        remove(temporary);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: write failed: %s", path, strerror(errno));
    }
    return sunlit__replace_with_temporary(temporary, path);
}
