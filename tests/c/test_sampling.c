/*
 * test_sampling.c — the sampling module: 1D/2D piecewise-constant
 * distributions and the warps. Its functions are internal (not exported by
 * the shared library), so this white-box test links the library's object
 * files (CMakeLists.txt, SUNLIT_WHITEBOX_TESTS) and includes its internal
 * header.
 */

#include "sampling/sampling.h"

#include "check.h"
#include "chi2.h"

#include <stdlib.h>

/* Significance 1e-2 shared by the chi-square tests below (Bonferroni). */
#define CHI2_TESTS 7
#define CHI2_ALPHA (0.01 / CHI2_TESTS)

static void test_1d(void)
{
    const double w[6] = {1.0, 0.0, 3.0, 2.0, 0.0, 0.5};
    sunlit__distribution_1d d;
    CHECK_OK(sunlit__distribution_1d_init(&d, w, 6));
    CHECK_NEAR(d.total, 6.5, 1e-12);
    double pmf_sum = 0.0;
    for (int k = 0; k < 6; ++k) {
        CHECK_NEAR(sunlit__distribution_1d_pmf(&d, k), w[k] / 6.5, 1e-12);
        pmf_sum += sunlit__distribution_1d_pmf(&d, k);
    }
    CHECK_NEAR(pmf_sum, 1.0, 1e-12);
    /* Zero-weight cells are never drawn, even at their cdf boundaries. */
    for (int k = 0; k <= 6; ++k) {
        int cell = sunlit__distribution_1d_sample_discrete(&d, d.cdf[k], NULL);
        CHECK(cell != 1 && cell != 4);
    }
    CHECK(sunlit__distribution_1d_sample_discrete(&d, 1.0, NULL) == 5);
    /* invert(sample(u)) = u, and the continuous pdf integrates to 1. */
    double worst = 0.0;
    for (int i = 0; i < 1000; ++i) {
        double u = (i + 0.37) / 1000.0, pdf;
        double x = sunlit__distribution_1d_sample_continuous(&d, u, &pdf);
        CHECK(pdf > 0.0);
        CHECK_NEAR(pdf, sunlit__distribution_1d_pdf(&d, x), 1e-12);
        worst = fmax(worst, fabs(sunlit__distribution_1d_invert(&d, x) - u));
    }
    CHECK(worst < 1e-12);
    double integral = 0.0;
    for (int i = 0; i < 6000; ++i)
        integral += sunlit__distribution_1d_pdf(&d, (i + 0.5) / 6000.0) / 6000.0;
    CHECK_NEAR(integral, 1.0, 1e-12);

    /* Chi-square of the discrete sampler. */
    test_rng rng = {0x1234567ULL};
    double observed[6] = {0}, expected[6];
    const int n = 200000;
    for (int i = 0; i < n; ++i)
        observed[sunlit__distribution_1d_sample_discrete(&d, test_rng_next(&rng), NULL)] += 1.0;
    for (int k = 0; k < 6; ++k)
        expected[k] = n * w[k] / 6.5;
    CHECK(observed[1] == 0.0 && observed[4] == 0.0);
    double p = test_chi2_pvalue(observed, expected, 6, NULL);
    printf("1d chi2 p = %.4f\n", p);
    CHECK(p > CHI2_ALPHA);

    /* Bad weights are refused, all-zero weights become uniform. */
    const double bad[2] = {1.0, -1.0}, zero[3] = {0, 0, 0};
    sunlit__distribution_1d e;
    CHECK_STATUS(sunlit__distribution_1d_init(&e, bad, 2), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_OK(sunlit__distribution_1d_init(&e, zero, 3));
    CHECK_NEAR(sunlit__distribution_1d_pmf(&e, 1), 1.0 / 3.0, 1e-12);
    sunlit__distribution_1d_free(&e);
    sunlit__distribution_1d_free(&d);
}

static void test_2d(void)
{
    enum { R = 7, C = 5 };
    double w[R * C];
    test_rng rng = {0xC0FFEEULL};
    for (int k = 0; k < R * C; ++k)
        w[k] = (k % 6 == 0) ? 0.0 : test_rng_next(&rng) * 3.0;
    sunlit__distribution_2d d;
    CHECK_OK(sunlit__distribution_2d_init(&d, w, R, C));
    double total = 0.0;
    for (int k = 0; k < R * C; ++k)
        total += w[k];
    double sum = 0.0;
    for (int r = 0; r < R; ++r)
        for (int c = 0; c < C; ++c) {
            CHECK_NEAR(sunlit__distribution_2d_pmf(&d, r, c), w[r * C + c] / total, 1e-12);
            sum += sunlit__distribution_2d_pmf(&d, r, c);
        }
    CHECK_NEAR(sum, 1.0, 1e-12);
    /* Round trip and pdf consistency. */
    double worst = 0.0;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 40; ++j) {
            double u0 = (i + 0.5) / 40.0, u1 = (j + 0.25) / 40.0, x[2], pdf, u[2];
            sunlit__distribution_2d_sample_continuous(&d, u0, u1, x, &pdf);
            CHECK(pdf > 0.0);
            CHECK_NEAR(pdf, sunlit__distribution_2d_pdf(&d, x), 1e-9);
            sunlit__distribution_2d_invert(&d, x, u);
            worst = fmax(worst, fmax(fabs(u[0] - u0), fabs(u[1] - u1)));
        }
    CHECK(worst < 1e-9);
    /* The continuous pdf integrates to 1 over the unit square. */
    double integral = 0.0;
    for (int i = 0; i < 350; ++i)
        for (int j = 0; j < 250; ++j) {
            double x[2] = {(i + 0.5) / 350.0, (j + 0.5) / 250.0};
            integral += sunlit__distribution_2d_pdf(&d, x) / (350.0 * 250.0);
        }
    CHECK_NEAR(integral, 1.0, 1e-9);
    /* Chi-square on the cells. */
    double observed[R * C] = {0}, expected[R * C];
    const int n = 300000;
    for (int i = 0; i < n; ++i) {
        int r, c;
        double rem[2];
        sunlit__distribution_2d_sample_discrete(&d, test_rng_next(&rng), test_rng_next(&rng), &r,
                                                &c, rem, NULL);
        CHECK(rem[0] >= 0.0 && rem[0] < 1.0 && rem[1] >= 0.0 && rem[1] < 1.0);
        observed[r * C + c] += 1.0;
    }
    for (int k = 0; k < R * C; ++k) {
        expected[k] = n * w[k] / total;
        if (w[k] == 0.0)
            CHECK(observed[k] == 0.0);
    }
    double p = test_chi2_pvalue(observed, expected, R * C, NULL);
    printf("2d chi2 p = %.4f\n", p);
    CHECK(p > CHI2_ALPHA);
    sunlit__distribution_2d_free(&d);
}

/* Chi-square of a warp over (cos theta, phi) bins, the expected mass of
 * each bin given analytically by `mass(mu_a, mu_b, dphi)`. */
static double warp_chi2(void (*warp)(double, double, double[3]),
                        double (*mass)(double, double, double), double mu_min)
{
    enum { NM = 20, NP = 40 };
    static double observed[NM * NP], expected[NM * NP];
    for (int k = 0; k < NM * NP; ++k)
        observed[k] = 0.0;
    test_rng rng = {0xABCDEF12345ULL};
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
        double w[3];
        warp(test_rng_next(&rng), test_rng_next(&rng), w);
        double mu = w[2];
        int a = (int)((mu - mu_min) / (1.0 - mu_min) * NM);
        double phi = atan2(w[1], w[0]);
        if (phi < 0.0)
            phi += 2.0 * SUNLIT__PI;
        int b = (int)(phi / (2.0 * SUNLIT__PI) * NP);
        if (a < 0 || a >= NM + 1 || b < 0 || b > NP)
            continue;
        if (a == NM)
            a = NM - 1;
        if (b == NP)
            b = NP - 1;
        observed[a * NP + b] += 1.0;
    }
    for (int a = 0; a < NM; ++a)
        for (int b = 0; b < NP; ++b) {
            double mu_a = mu_min + (1.0 - mu_min) * a / NM;
            double mu_b = mu_min + (1.0 - mu_min) * (a + 1) / NM;
            expected[a * NP + b] = n * mass(mu_a, mu_b, 2.0 * SUNLIT__PI / NP);
        }
    return test_chi2_pvalue(observed, expected, NM * NP, NULL);
}

static double cosine_mass(double mu_a, double mu_b, double dphi)
{
    return 0.5 * (mu_b * mu_b - mu_a * mu_a) * dphi / SUNLIT__PI;
}

static double sphere_mass(double mu_a, double mu_b, double dphi)
{
    return (mu_b - mu_a) * dphi / (4.0 * SUNLIT__PI);
}

static double hemisphere_mass(double mu_a, double mu_b, double dphi)
{
    return (mu_b - mu_a) * dphi / (2.0 * SUNLIT__PI);
}

static void test_warps(void)
{
    double p = warp_chi2(sunlit__warp_cosine_hemisphere, cosine_mass, 0.0);
    printf("cosine hemisphere chi2 p = %.4f\n", p);
    CHECK(p > CHI2_ALPHA);
    p = warp_chi2(sunlit__warp_uniform_sphere, sphere_mass, -1.0);
    printf("uniform sphere chi2 p = %.4f\n", p);
    CHECK(p > CHI2_ALPHA);
    p = warp_chi2(sunlit__warp_uniform_hemisphere, hemisphere_mass, 0.0);
    printf("uniform hemisphere chi2 p = %.4f\n", p);
    CHECK(p > CHI2_ALPHA);

    /* Unit length, the pdfs, and the inverses. */
    double worst_len = 0.0, worst_inv = 0.0;
    for (int i = 0; i < 50; ++i)
        for (int j = 0; j < 50; ++j) {
            double u0 = (i + 0.5) / 50.0, u1 = (j + 0.5) / 50.0, w[3], u[2];
            sunlit__warp_cosine_hemisphere(u0, u1, w);
            worst_len = fmax(worst_len, fabs(sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) - 1));
            CHECK(w[2] >= 0.0);
            CHECK_NEAR(sunlit__warp_cosine_hemisphere_pdf_w(w), w[2] / SUNLIT__PI, 1e-15);
            sunlit__warp_cosine_hemisphere_invert(w, u);
            worst_inv = fmax(worst_inv, fmax(fabs(u[0] - u0), fabs(u[1] - u1)));
            sunlit__warp_uniform_sphere(u0, u1, w);
            worst_len = fmax(worst_len, fabs(sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) - 1));
        }
    CHECK(worst_len < 1e-12);
    CHECK(worst_inv < 1e-9);
    CHECK_NEAR(sunlit__warp_uniform_sphere_pdf_w(), 1.0 / (4.0 * SUNLIT__PI), 1e-15);
    double down[3] = {0, 0, -1};
    CHECK(sunlit__warp_uniform_hemisphere_pdf_w(down) == 0.0);
}

/* A one-cell-lit distribution: every sample lands in the single lit cell. */
static void test_single_cell(void)
{
    enum { R = 16, C = 32 };
    static double w[R * C];
    w[5 * C + 17] = 1.0;
    sunlit__distribution_2d d;
    CHECK_OK(sunlit__distribution_2d_init(&d, w, R, C));
    test_rng rng = {99};
    for (int i = 0; i < 1000; ++i) {
        int r, c;
        double rem[2], pmf;
        sunlit__distribution_2d_sample_discrete(&d, test_rng_next(&rng), test_rng_next(&rng), &r,
                                                &c, rem, &pmf);
        CHECK(r == 5 && c == 17);
        CHECK_NEAR(pmf, 1.0, 1e-15);
    }
    sunlit__distribution_2d_free(&d);
}

/* The shared binary search: the largest k in [0, count - 1] with
 * nodes[k] <= x, against a linear scan, on axes with repeated nodes, for
 * the three element types; NaN and values below the first node give 0. */
static void test_search(void)
{
    const double axis[7] = {0.0, 1.0, 1.0, 2.5, 4.0, 4.0, 9.0};
    for (int count = 1; count <= 7; ++count)
        for (double x = -1.0; x <= 10.0; x += 0.25) {
            int expect = 0;
            for (int k = 1; k < count; ++k)
                if (axis[k] <= x)
                    expect = k;
            CHECK(sunlit__search_sorted(axis, count, x) == expect);
            uint32_t ax32[7];
            int64_t ax64[7];
            for (int k = 0; k < 7; ++k) {
                ax32[k] = (uint32_t)(axis[k] * 4);
                ax64[k] = (int64_t)(axis[k] * 4) - 8;
            }
            if (x >= 0.0)
                CHECK(sunlit__search_sorted_u32(ax32, count, (uint32_t)(x * 4)) == expect);
            CHECK(sunlit__search_sorted_i64(ax64, count, (int64_t)floor(x * 4) - 8) == expect);
        }
    CHECK(sunlit__search_sorted(axis, 7, NAN) == 0);
}

/* The 32-bit fixed-point rows: probabilities within count / 2^32 of the
 * weights, every positive cell drawable (even 1e-30 of the row beside a
 * sun), zero cells never drawn, chi-square of the draws. */
static void test_cdf32(void)
{
    enum { N = 9 };
    const double w[N] = {0.0, 1e-30, 3.0, 0.0, 1e6, 2.0, 0.0, 0.5, 0.0};
    uint32_t start[N];
    double total = sunlit__cdf32_build(w, N, start);
    CHECK_NEAR(total, 1e6 + 5.5 + 1e-30, 1e-9);
    double sum = 0.0;
    for (int k = 0; k < N; ++k) {
        double p = sunlit__cdf32_pmf(start, N, k);
        sum += p;
        if (w[k] > 0.0)
            CHECK(p > 0.0);
        else
            CHECK(p == 0.0);
        CHECK_NEAR(p, w[k] / total, N / SUNLIT__CDF32_TICKS);
    }
    CHECK_NEAR(sum, 1.0, 1e-15);
    /* The cell a tick belongs to, at both ends of each cell. */
    for (int k = 0; k < N; ++k) {
        if (w[k] == 0.0)
            continue;
        double lo = start[k] / SUNLIT__CDF32_TICKS;
        CHECK(sunlit__cdf32_sample(start, N, lo, NULL) == k);
    }
    CHECK(sunlit__cdf32_sample(start, N, 0.0, NULL) == 1);
    CHECK(sunlit__cdf32_sample(start, N, 1.0, NULL) == 7);
    double r;
    CHECK(sunlit__cdf32_sample(start, N, 0x1.fffffffffffffp-1, &r) == 7);
    CHECK(r >= 0.0 && r < 1.0);
    /* Draws against the probabilities (the 1e-30 cell pooled). */
    const double w2[N] = {1.0, 0.0, 3.0, 2.0, 0.0, 0.25, 7.0, 0.0, 1.5};
    sunlit__cdf32_build(w2, N, start);
    double observed[N] = {0}, expected[N];
    test_rng rng = {77};
    const int n = 200000;
    int bad_remainder = 0;
    for (int i = 0; i < n; ++i) {
        int k = sunlit__cdf32_sample(start, N, test_rng_next(&rng), &r);
        observed[k] += 1.0;
        bad_remainder += !(r >= 0.0 && r < 1.0);
    }
    for (int k = 0; k < N; ++k)
        expected[k] = n * sunlit__cdf32_pmf(start, N, k);
    CHECK(bad_remainder == 0);
    CHECK(observed[1] == 0.0 && observed[4] == 0.0 && observed[7] == 0.0);
    CHECK(test_chi2_pvalue(observed, expected, N, NULL) > CHI2_ALPHA);
    /* An all-zero row. */
    const double zeros[3] = {0, 0, 0};
    CHECK(sunlit__cdf32_build(zeros, 3, start) == 0.0);
    CHECK(sunlit__cdf32_sample(start, 3, 0.4, NULL) == 2);
}

/* The guided searches (guide.c) against the plain ones: the same cell and
 * the same remainder, bit for bit, for every u drawn and at the cells' own
 * ends (where a rounded u * cuts could pick the neighbouring cut), on
 * uneven weights with empty cells (a sun in its row), with more and fewer
 * cuts than cells, one cell, and all-zero weights. */
static void test_guides(void)
{
    enum { N = 61 };
    double w[N];
    for (int k = 0; k < N; ++k)
        w[k] = (k % 7 == 3) ? 0.0 : 1.0 + (k % 5);
    w[20] = 1e7; /* the sun */
    w[21] = 1e-25;
    w[N - 1] = 0.0;
    const int cell_counts[3] = {N, 1, 5};
    const int cut_counts[4] = {1, 7, N, 4 * N};
    test_rng rng = {4242};
    int differ = 0, tried = 0;
    for (int c = 0; c < 3; ++c) {
        int n = cell_counts[c];
        for (int zero = 0; zero < 2; ++zero) {
            double *weights = malloc((size_t)n * sizeof *weights);
            for (int k = 0; k < n; ++k)
                weights[k] = zero ? 0.0 : w[k];
            uint32_t start[N];
            sunlit__cdf32_build(weights, n, start);
            sunlit__distribution_1d d;
            CHECK_OK(sunlit__distribution_1d_init(&d, weights, n));
            for (int g = 0; g < 4; ++g) {
                int cuts = cut_counts[g];
                uint32_t *guide32 = malloc((size_t)(cuts + 1) * sizeof *guide32);
                int *guide = malloc((size_t)(cuts + 1) * sizeof *guide);
                sunlit__cdf32_guide_build(start, n, cuts, guide32);
                sunlit__distribution_1d_guide_build(&d, cuts, guide);
                for (int i = 0; i < 20000 + 4 * n; ++i) {
                    double u;
                    if (i < 4 * n) { /* at and next to the cells' ends */
                        int k = i / 4;
                        double e32 = start[k] / SUNLIT__CDF32_TICKS;
                        double edge = (i % 2) ? d.cdf[k] : e32;
                        u = (i % 4 < 2) ? edge : nextafter(edge, 2.0);
                        if (u > 1.0)
                            u = 1.0;
                    } else {
                        u = test_rng_next(&rng);
                    }
                    double r1, r2, q1, q2;
                    int a = sunlit__cdf32_sample(start, n, u, &r1);
                    int b = sunlit__cdf32_sample_guided(start, n, guide32, cuts, u, &r2);
                    int e = sunlit__distribution_1d_sample_discrete(&d, u, &q1);
                    int f = sunlit__distribution_1d_sample_discrete_guided(&d, guide, cuts, u,
                                                                           &q2);
                    differ += a != b || r1 != r2 || e != f || q1 != q2;
                    ++tried;
                }
                free(guide32);
                free(guide);
            }
            sunlit__distribution_1d_free(&d);
            free(weights);
        }
    }
    printf("  guided searches: %d of %d draws differ from the plain search\n", differ, tried);
    CHECK(tried > 100000);
    CHECK(differ == 0);
}

int main(void)
{
    test_search();
    test_guides();
    test_cdf32();
    test_1d();
    test_2d();
    test_warps();
    test_single_cell();
    return check_report("test_sampling");
}
