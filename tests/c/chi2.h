/*
 * chi2.h — Pearson's chi-square goodness-of-fit test for the samplers'
 * tests, in the manner of Mitsuba's chi2.py: cells whose expected count is
 * below 5 are pooled into one cell, the statistic is compared with the
 * chi-square distribution of (cells - 1) degrees of freedom, and the test
 * fails when the p-value is below a significance level divided by the
 * number of tests run (Bonferroni correction). Also a small deterministic
 * random number generator (xorshift64*, Vigna 2016) for reproducible runs.
 */
#ifndef SUNLIT_TEST_CHI2_H
#define SUNLIT_TEST_CHI2_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>

typedef struct test_rng {
    uint64_t state;
} test_rng;

static inline double test_rng_next(test_rng *rng)
{
    rng->state ^= rng->state >> 12;
    rng->state ^= rng->state << 25;
    rng->state ^= rng->state >> 27;
    uint64_t x = rng->state * 0x2545F4914F6CDD1DULL;
    return (double)(x >> 11) * 0x1.0p-53; /* [0, 1) */
}

/* Regularised upper incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a): the
 * series of P for x < a + 1, Lentz's continued fraction for Q otherwise. */
static inline double test_gamma_q(double a, double x)
{
    if (x <= 0.0)
        return 1.0;
    double log_prefix = a * log(x) - x - lgamma(a);
    if (x < a + 1.0) {
        double term = 1.0 / a, sum = term;
        for (int n = 1; n < 10000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (fabs(term) < fabs(sum) * 1e-15)
                break;
        }
        return 1.0 - sum * exp(log_prefix);
    }
    double tiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
    for (int n = 1; n < 10000; ++n) {
        double an = -n * (n - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < tiny)
            d = tiny;
        c = b + an / c;
        if (fabs(c) < tiny)
            c = tiny;
        d = 1.0 / d;
        double delta = d * c;
        h *= delta;
        if (fabs(delta - 1.0) < 1e-15)
            break;
    }
    return exp(log_prefix) * h;
}

/* p-value of observed counts against expected counts (same total), with
 * low-expected pooling. *dof receives the degrees of freedom. */
static inline double test_chi2_pvalue(const double *observed, const double *expected, int cells,
                                      int *dof_out)
{
    double stat = 0.0, pooled_o = 0.0, pooled_e = 0.0;
    int used = 0;
    for (int k = 0; k < cells; ++k) {
        if (expected[k] < 5.0) {
            pooled_o += observed[k];
            pooled_e += expected[k];
            continue;
        }
        double diff = observed[k] - expected[k];
        stat += diff * diff / expected[k];
        ++used;
    }
    if (pooled_e > 0.0) {
        double diff = pooled_o - pooled_e;
        if (pooled_e >= 5.0 || used == 0) {
            stat += diff * diff / pooled_e;
            ++used;
        } else if (pooled_o > 5.0 * (pooled_e + 1.0)) {
            /* Many samples where almost none were expected: a sure failure. */
            stat += 1e9;
        }
    }
    int dof = used - 1;
    if (dof_out)
        *dof_out = dof;
    if (dof < 1)
        return 1.0;
    return test_gamma_q(0.5 * dof, 0.5 * stat);
}

#endif
