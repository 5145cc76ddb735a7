/*
 * test_sampler.c — the samplers of native/src/render/sampler.h (white-box).
 *
 * What is proved, for the Owen-scrambled Sobol sampler (Burley, "Practical
 * Hash-based Owen Scrambling", JCGT 2020), and the uniformity for the
 * independent one too:
 *   - every dimension is uniform: a chi-square over 64 bins (p-value,
 *     Bonferroni over the tests run) of one sample per pixel over 32768
 *     pixels, for dimensions 0..47 and two sample indices; each pair of
 *     dimensions is uniform on the square (16 x 16 bins);
 *   - stratification: the first 2^k points of either replicate of one
 *     pixel (samples r, r + 2, ..., r + 2 (2^k - 1)) in any pair (camera
 *     and padded pairs, several pixels, seeds, k = 1..12) put exactly one
 *     point in each of the 2^k elementary intervals of each shape 2^-a x
 *     2^-(k-a): the (0,2)-sequence's nets survive the index shuffle and the
 *     Owen scramble; the two replicates together are not such nets (they
 *     are independent scrambles, which is what the error estimate needs);
 *   - decorrelation: the correlation coefficient between two dimensions of
 *     different pairs of one pixel, between the two of one pair, between
 *     one dimension of neighbouring pixels and between the two replicates'
 *     points of one index is within 5 standard errors (1 / sqrt(n)) of 0;
 *   - determinism: the same (pixel, sample, seed, dimension) gives the
 *     same bits, whatever was drawn before; another pixel, sample or seed
 *     other numbers; the independent sampler ignores the dimension
 *     counter (its stream is the one it always was).
 */
#include "check.h"
#include "chi2.h"
#include "render/sampler.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define UNIFORM_TESTS (2 * (2 * 48 + 2 * 24)) /* both samplers */
#define ALPHA (1e-3 / UNIFORM_TESTS)

static float draw_at(int kind, uint32_t x, uint32_t y, uint32_t s, uint64_t seed, uint32_t d)
{
    sunlit__sampler sm;
    sunlit__sampler_start_kind(&sm, kind, x, y, s, seed);
    if (kind == SUNLIT__SAMPLER_SOBOL) {
        sunlit__sampler_set_dimension(&sm, d);
        return sunlit__sampler_next(&sm);
    }
    float u = 0.0f;
    for (uint32_t k = 0; k <= d; ++k)
        u = sunlit__sampler_next(&sm);
    return u;
}

static void test_uniform(int kind)
{
    enum { PIXELS_X = 256, PIXELS_Y = 128, BINS = 64, BINS2 = 16 };
    const int n = PIXELS_X * PIXELS_Y;
    const uint32_t samples[2] = {0, 777};
    double worst = 1.0, worst2 = 1.0;
    int failed = 0;
    double *column = malloc(sizeof(double) * 48 * (size_t)n);
    for (int si = 0; si < 2; ++si) {
        for (int y = 0; y < PIXELS_Y; ++y)
            for (int x = 0; x < PIXELS_X; ++x) {
                sunlit__sampler sm;
                sunlit__sampler_start_kind(&sm, kind, (uint32_t)x, (uint32_t)y, samples[si], 3);
                for (int d = 0; d < 48; ++d)
                    column[(size_t)d * n + y * PIXELS_X + x] = sunlit__sampler_next(&sm);
            }
        for (int d = 0; d < 48; ++d) {
            double observed[BINS] = {0}, expected[BINS];
            for (int b = 0; b < BINS; ++b)
                expected[b] = (double)n / BINS;
            for (int i = 0; i < n; ++i) {
                double u = column[(size_t)d * n + i];
                CHECK(u >= 0.0 && u < 1.0);
                observed[(int)(u * BINS)] += 1.0;
            }
            double p = test_chi2_pvalue(observed, expected, BINS, NULL);
            worst = p < worst ? p : worst;
            failed += !(p > ALPHA);
        }
        for (int q = 0; q < 24; ++q) {
            static double observed[BINS2 * BINS2], expected[BINS2 * BINS2];
            for (int b = 0; b < BINS2 * BINS2; ++b) {
                observed[b] = 0.0;
                expected[b] = (double)n / (BINS2 * BINS2);
            }
            for (int i = 0; i < n; ++i) {
                int a = (int)(column[(size_t)(2 * q) * n + i] * BINS2);
                int b = (int)(column[(size_t)(2 * q + 1) * n + i] * BINS2);
                observed[a * BINS2 + b] += 1.0;
            }
            double p = test_chi2_pvalue(observed, expected, BINS2 * BINS2, NULL);
            worst2 = p < worst2 ? p : worst2;
            failed += !(p > ALPHA);
        }
    }
    free(column);
    printf("uniform (%s): smallest p-value %.4g per dimension (96 tests), %.4g per pair "
           "(48 tests), threshold %.2g\n",
           kind == SUNLIT__SAMPLER_SOBOL ? "sobol" : "independent", worst, worst2, ALPHA);
    CHECK(failed == 0);
}

/* One point in each elementary interval of each shape: the first 2^k
 * points of replicate `replicate` (0, 1; 2 = the first 2^k samples of
 * both, interleaved) of pixel (x, y), pair `pair`. */
static int stratified(uint32_t x, uint32_t y, uint64_t seed, uint32_t pair, int k,
                      uint32_t replicate)
{
    const uint32_t n = 1u << k;
    uint32_t *u = malloc(sizeof *u * n), *v = malloc(sizeof *v * n);
    unsigned char *seen = malloc(n);
    int ok = 1;
    for (uint32_t s = 0; s < n; ++s) {
        sunlit__sampler sm;
        uint32_t sample = replicate < SUNLIT__SOBOL_REPLICATES
                              ? SUNLIT__SOBOL_REPLICATES * s + replicate
                              : s;
        sunlit__sampler_start_sobol(&sm, x, y, sample, seed);
        sunlit__sampler_set_dimension(&sm, 2 * pair);
        /* The float's 24 bits decide the intervals (k <= 24). */
        float a = sunlit__sampler_next(&sm), b = sunlit__sampler_next(&sm);
        u[s] = (uint32_t)(a * 0x1p24f);
        v[s] = (uint32_t)(b * 0x1p24f);
    }
    for (int a = 0; a <= k && ok; ++a) {
        memset(seen, 0, n);
        for (uint32_t s = 0; s < n; ++s) {
            uint32_t cx = a ? u[s] >> (24 - a) : 0, cy = (k - a) ? v[s] >> (24 - (k - a)) : 0;
            uint32_t cell = (cx << (k - a)) | cy;
            if (seen[cell]++)
                ok = 0;
        }
    }
    free(u);
    free(v);
    free(seen);
    return ok;
}

static void test_stratified(void)
{
    const uint32_t pixels[4][2] = {{0, 0}, {1, 0}, {517, 33}, {65535, 65535}};
    const uint32_t pairs[5] = {0, 1, 2, 7, 500};
    const uint64_t seeds[2] = {0, 0x123456789ull};
    int bad = 0, checked = 0, interleaved_ok = 0;
    for (int pi = 0; pi < 4; ++pi)
        for (int qi = 0; qi < 5; ++qi)
            for (int si = 0; si < 2; ++si)
                for (int k = 1; k <= 12; ++k) {
                    for (uint32_t r = 0; r < SUNLIT__SOBOL_REPLICATES; ++r) {
                        bad += !stratified(pixels[pi][0], pixels[pi][1], seeds[si], pairs[qi],
                                           k, r);
                        ++checked;
                    }
                    if (k >= 4)
                        interleaved_ok += stratified(pixels[pi][0], pixels[pi][1], seeds[si],
                                                     pairs[qi], k, SUNLIT__SOBOL_REPLICATES);
                }
    printf("stratified: %d of %d (pixel, pair, seed, 2^k, replicate) point sets hold one "
           "point in every elementary interval; the two replicates interleaved do in %d of "
           "360 (k >= 4)\n",
           checked - bad, checked, interleaved_ok);
    CHECK(bad == 0);
    /* Independent replicates: together they are two nets, not one (a
     * shared scramble would make them one and their difference useless
     * for the error). */
    CHECK(interleaved_ok == 0);
    /* The test can fail: independent numbers are not stratified. */
    int independent_ok = 1;
    {
        const uint32_t n = 256;
        unsigned char seen[256] = {0};
        for (uint32_t s = 0; s < n; ++s) {
            sunlit__sampler sm;
            sunlit__sampler_start(&sm, 5, 5, s, 0);
            float a = sunlit__sampler_next(&sm), b = sunlit__sampler_next(&sm);
            uint32_t cell = ((uint32_t)(a * 16.0f) << 4) | (uint32_t)(b * 16.0f);
            if (seen[cell]++)
                independent_ok = 0;
        }
    }
    CHECK(!independent_ok);
}

/* The correlation coefficient of n pairs (a_i, b_i). */
static double correlation(const double *a, const double *b, int n)
{
    double ma = 0.0, mb = 0.0;
    for (int i = 0; i < n; ++i) {
        ma += a[i] / n;
        mb += b[i] / n;
    }
    double sab = 0.0, saa = 0.0, sbb = 0.0;
    for (int i = 0; i < n; ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / sqrt(saa * sbb);
}

static void test_decorrelated(void)
{
    enum { PX = 64, SPP = 256 };
    const int n = PX * SPP;
    double *a = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n);
    /* {dimension a, dimension b, pixel offset in x of b} */
    const int cases[][3] = {{0, 2, 0}, {0, 1, 0}, {2, 3, 0}, {4, 6, 0}, {5, 7, 0},
                            {4, 14, 0}, {0, 40, 0}, {13, 15, 0}, {0, 0, 1}, {1, 1, 1},
                            {4, 4, 1}, {9, 9, 1}, {2, 4, 1}};
    const int count = (int)(sizeof cases / sizeof cases[0]);
    double worst = 0.0;
    for (int c = 0; c < count; ++c) {
        int i = 0;
        for (int p = 0; p < PX; ++p)
            for (int s = 0; s < SPP; ++s, ++i) {
                a[i] = draw_at(SUNLIT__SAMPLER_SOBOL, (uint32_t)(2 * p), 9, (uint32_t)s, 11,
                               (uint32_t)cases[c][0]);
                b[i] = draw_at(SUNLIT__SAMPLER_SOBOL, (uint32_t)(2 * p + cases[c][2]), 9,
                               (uint32_t)s, 11, (uint32_t)cases[c][1]);
            }
        double r = correlation(a, b, n);
        double z = fabs(r) * sqrt((double)n);
        worst = z > worst ? z : worst;
        if (!(z < 5.0))
            printf("decorrelated: dimensions %d, %d (pixel +%d): r = %.4f (%.1f sigma)\n",
                   cases[c][0], cases[c][1], cases[c][2], r, z);
        CHECK(z < 5.0);
    }
    /* The replicates: point i of replicate 0 (sample 2 i) against point i
     * of replicate 1 (sample 2 i + 1), same dimension. */
    const int replicate_dims[4] = {0, 1, 4, 11};
    for (int c = 0; c < 4; ++c) {
        int i = 0;
        for (int p = 0; p < PX; ++p)
            for (int s = 0; s < SPP; ++s, ++i) {
                a[i] = draw_at(SUNLIT__SAMPLER_SOBOL, (uint32_t)p, 9, (uint32_t)(2 * s), 11,
                               (uint32_t)replicate_dims[c]);
                b[i] = draw_at(SUNLIT__SAMPLER_SOBOL, (uint32_t)p, 9, (uint32_t)(2 * s + 1), 11,
                               (uint32_t)replicate_dims[c]);
            }
        double z = fabs(correlation(a, b, n)) * sqrt((double)n);
        worst = z > worst ? z : worst;
        if (!(z < 5.0))
            printf("decorrelated: replicates, dimension %d: %.1f sigma\n", replicate_dims[c], z);
        CHECK(z < 5.0);
    }
    printf("decorrelated: %d cases of %d pairs (4 of them the two replicates), largest |r| "
           "%.2f standard errors\n",
           count + 4, n, worst);
    /* The test can fail: one dimension against itself is correlated. */
    int i = 0;
    for (int p = 0; p < PX; ++p)
        for (int s = 0; s < SPP; ++s, ++i) {
            a[i] = draw_at(SUNLIT__SAMPLER_SOBOL, (uint32_t)p, 9, (uint32_t)s, 11, 6);
            b[i] = 1.0 - a[i];
        }
    CHECK(fabs(correlation(a, b, n)) > 0.99);
    free(a);
    free(b);
}

static void test_determinism(void)
{
    /* The same numbers whatever was drawn before: dimension d read
     * directly and after drawing others. */
    int same = 1, differ_pixel = 0, differ_sample = 0, differ_seed = 0, differ_dim = 0;
    for (uint32_t d = 0; d < 40; ++d) {
        sunlit__sampler s1, s2;
        sunlit__sampler_start_sobol(&s1, 3, 4, 5, 6);
        sunlit__sampler_start_sobol(&s2, 3, 4, 5, 6);
        for (uint32_t k = 0; k < d; ++k)
            (void)sunlit__sampler_next(&s2);
        sunlit__sampler_set_dimension(&s1, d);
        uint32_t a = sunlit__sampler_next_u32(&s1), b = sunlit__sampler_next_u32(&s2);
        same &= a == b;
        differ_pixel += draw_at(SUNLIT__SAMPLER_SOBOL, 4, 4, 5, 6, d) !=
                        draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 6, d);
        differ_sample += draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 6, 6, d) !=
                         draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 6, d);
        differ_seed += draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 7, d) !=
                       draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 6, d);
        differ_dim += draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 6, d + 1) !=
                      draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 6, d);
        /* Twice the same: bit for bit. */
        same &= draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 6, d) ==
                draw_at(SUNLIT__SAMPLER_SOBOL, 3, 4, 5, 6, d);
    }
    CHECK(same);
    CHECK(differ_pixel >= 38 && differ_sample >= 38 && differ_seed >= 38 && differ_dim >= 38);

    /* The independent sampler ignores the counter: its stream is PCG32's
     * as before (the images of the independent sampler are unchanged). */
    sunlit__sampler i1, i2;
    sunlit__sampler_start(&i1, 1, 2, 3, 4);
    sunlit__sampler_start_kind(&i2, SUNLIT__SAMPLER_INDEPENDENT, 1, 2, 3, 4);
    int stream_same = 1;
    for (int k = 0; k < 64; ++k) {
        sunlit__sampler_set_dimension(&i2, (uint32_t)(1000 - k));
        stream_same &= sunlit__sampler_next_u32(&i1) == sunlit__sampler_next_u32(&i2);
    }
    CHECK(stream_same);
    /* Known values of the independent stream, taken from the sampler as it
     * was before the Sobol sampler existed (the regression images depend on
     * them). */
    const uint32_t known[8] = {0x58b086d2u, 0xf01662cdu, 0xcf0397d7u, 0xf8455bd8u,
                               0xf822ecdau, 0x328ea396u, 0x12986e33u, 0x4a06206eu};
    sunlit__sampler r;
    int known_same = 1;
    sunlit__sampler_start(&r, 0, 0, 0, 0);
    for (int k = 0; k < 4; ++k)
        known_same &= sunlit__sampler_next_u32(&r) == known[k];
    sunlit__sampler_start(&r, 17, 3, 9, 12345);
    for (int k = 4; k < 8; ++k)
        known_same &= sunlit__sampler_next_u32(&r) == known[k];
    CHECK(known_same);
}

int main(void)
{
    test_uniform(SUNLIT__SAMPLER_SOBOL);
    test_uniform(SUNLIT__SAMPLER_INDEPENDENT);
    test_stratified();
    test_decorrelated();
    test_determinism();
    return check_report("test_sampler");
}
