/*
 * check.h — the minimal assertion layer of the C tests. A failed check
 * prints where and why and counts; main() returns the count, so ctest sees
 * a failure without the test stopping at the first one.
 */
#ifndef SUNLIT_TEST_CHECK_H
#define SUNLIT_TEST_CHECK_H

#include "sunlit.h"

#include <math.h>
#include <stdio.h>

static int check_failures = 0;
static int check_count = 0;

#define CHECK(condition)                                                              \
    do {                                                                              \
        ++check_count;                                                                \
        if (!(condition)) {                                                           \
            ++check_failures;                                                         \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #condition); \
        }                                                                             \
    } while (0)

/* |actual - expected| <= tolerance, printing both on failure. */
#define CHECK_NEAR(actual, expected, tolerance)                                           \
    do {                                                                                  \
        ++check_count;                                                                    \
        double check_a_ = (double)(actual), check_e_ = (double)(expected);                \
        if (!(fabs(check_a_ - check_e_) <= (double)(tolerance))) {                        \
            ++check_failures;                                                             \
            fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.10g, expected %.10g +- %g\n", \
                    __FILE__, __LINE__, #actual, check_a_, check_e_, (double)(tolerance)); \
        }                                                                                 \
    } while (0)

/* |actual / expected - 1| <= tolerance. */
#define CHECK_REL(actual, expected, tolerance)                                               \
    do {                                                                                     \
        ++check_count;                                                                       \
        double check_a_ = (double)(actual), check_e_ = (double)(expected);                   \
        if (!(fabs(check_a_ - check_e_) <= (double)(tolerance) * fabs(check_e_))) {          \
            ++check_failures;                                                                \
            fprintf(stderr, "%s:%d: CHECK_REL failed: %s = %.10g, expected %.10g (rel %g)\n", \
                    __FILE__, __LINE__, #actual, check_a_, check_e_, (double)(tolerance));   \
        }                                                                                    \
    } while (0)

/* A call must return `expected`; prints the library's message otherwise. */
#define CHECK_STATUS(call, expected)                                                   \
    do {                                                                               \
        ++check_count;                                                                 \
        sunlit_status check_s_ = (call);                                               \
        if (check_s_ != (expected)) {                                                  \
            ++check_failures;                                                          \
            fprintf(stderr, "%s:%d: %s returned %s, expected %s (%s)\n", __FILE__,      \
                    __LINE__, #call, sunlit_status_name(check_s_),                     \
                    sunlit_status_name(expected), sunlit_last_error());                \
        }                                                                              \
    } while (0)

#define CHECK_OK(call) CHECK_STATUS(call, SUNLIT_OK)

/* End of main(): one summary line, exit status = number of failures. */
static inline int check_report(const char *suite)
{
    printf("%s: %d checks, %d failed\n", suite, check_count, check_failures);
    return check_failures ? 1 : 0;
}

#endif
