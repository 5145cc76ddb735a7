/*
 * test_environment_fast.c — the tracer's float fast paths of the
 * environment (environment.h), which the shared library does not export:
 * a white-box test, linked with the library's object files
 * (CMakeLists.txt, SUNLIT_WHITEBOX_TESTS). The float path must agree with itself exactly (a
 * sample's pdf is pdf_f of the float direction returned, its rgb eval_f of
 * it) and with the public double path to float precision.
 */

#include "environment/environment.h"
#include "sampling/sampling.h"

#include "check.h"
#include "chi2.h"

#include <string.h>

static void test_float_paths(void)
{
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 256;
    sp.supersampling = 1;
    sp.threads = 1;
    sunlit_image *sky = NULL;
    CHECK(sunlit_sky_render(&sp, &sky, NULL, NULL) == SUNLIT_OK);
    if (!sky)
        return;
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    sunlit_environment_rotation_z(33.0, p.rotation);
    p.strength = 0.75;
    sunlit_environment *env = NULL;
    CHECK_OK(sunlit_environment_create(sky, NULL, &p, &env));
    test_rng rng = {21};
    int self_mismatch = 0, far = 0, zero = 0, pulled = 0;
    for (int i = 0; i < 100000; ++i) {
        float u1 = (float)test_rng_next(&rng), u2 = (float)test_rng_next(&rng);
        if (u1 >= 1.0f)
            u1 = 0x1.fffffep-1f;
        if (u2 >= 1.0f)
            u2 = 0x1.fffffep-1f;
        float d[3], rgb[3], look[3];
        float pdf = sunlit__environment_sample_f(env, u1, u2, d, rgb);
        sunlit__environment_eval_f(env, d, 0, look);
        if (pdf != sunlit__environment_pdf_f(env, d) || memcmp(rgb, look, sizeof rgb) != 0)
            ++self_mismatch;
        if (!(pdf > 0.0f))
            ++zero;
        /* The double path on the same numbers draws the same pixel, so the
         * same density to float rounding, and the same point but where the
         * float rounding of a point at a pixel's edge made the float path
         * pull it towards the centre (within a pixel, 2 pi / 256). */
        double dd[3], rgb_d[3];
        double pdf_d = sunlit__environment_sample(env, u1, u2, dd, rgb_d);
        double gap = fmax(fabs(dd[0] - d[0]), fmax(fabs(dd[1] - d[1]), fabs(dd[2] - d[2])));
        if (fabs(pdf - pdf_d) > 1e-6 * pdf_d || gap > 2 * 3.14159265 / 256)
            ++far;
        if (gap > 1e-6)
            ++pulled;
    }
    CHECK(self_mismatch == 0);
    CHECK(zero == 0);
    CHECK(far == 0);
    printf("  float path: %d of 100000 points pulled off the double path's\n", pulled);
    CHECK(pulled < 100); /* only points within float rounding of an edge */
    /* Light sampling helper on a delta and a cone built by hand. */
    sunlit__environment_light l;
    memset(&l, 0, sizeof l);
    l.direction[2] = 1.0;
    l.irradiance[0] = l.irradiance[1] = l.irradiance[2] = 2.0;
    double w[3], weight[3], pdf;
    sunlit__environment_light_sample(&l, 0.3, 0.6, w, weight, &pdf);
    CHECK(pdf == 0.0 && w[2] == 1.0 && weight[1] == 2.0);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(sky);
}

int main(void)
{
    test_float_paths();
    return check_report("test_environment_fast");
}
