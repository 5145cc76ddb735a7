/*
 * bench_correct.c — speed and accuracy of the sun corrections (module
 * correct): for CIE clear skies rendered at several sun elevations and map
 * widths, the sun divided by 8, it prints the time of each call and the
 * errors of the round trip (E_n after compensation with the IES ratio and
 * after reconstruction from a time one hour off and an azimuth 5 degrees
 * off, the fitted time and azimuth).
 */
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <time.h>

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static sunlit_image *underestimate(const sunlit_image *map)
{
    sunlit_extraction *ex = NULL;
    sunlit_image *residual = NULL, *out = NULL;
    if (sunlit_detect(map, NULL, &ex) || sunlit_extraction_residual(ex, map, &residual) ||
        sunlit_image_clone(map, &out))
        return NULL;
    size_t n = (size_t)sunlit_image_width(map) * sunlit_image_height(map) * 3;
    const float *m = sunlit_image_pixels(map), *r = sunlit_image_pixels(residual);
    float *o = sunlit_image_pixels_mutable(out);
    for (size_t i = 0; i < n; ++i)
        o[i] = r[i] + (m[i] - r[i]) / 8.0f;
    sunlit_image_destroy(residual);
    sunlit_extraction_destroy(ex);
    return out;
}

int main(void)
{
    /* Denver, 21 June 2024: clock times giving elevations from low to high. */
    static const int hours[] = {6, 7, 9, 11};
    static const int widths[] = {1024, 2048};
    printf("%-6s %-6s %-8s %-10s %-10s %-10s %-10s %-10s %-9s %-9s\n", "width", "elev",
           "comp_ms", "recon_ms", "comp_err%", "recon_err%", "dt_min", "daz_deg", "fit_us",
           "nits_err%");
    for (size_t wi = 0; wi < 2; ++wi) {
        for (size_t hi = 0; hi < 4; ++hi) {
            sunlit_solar_params solar;
            sunlit_solar_params_init(&solar);
            solar.latitude_deg = 39.742476;
            solar.longitude_deg = -105.1786;
            sunlit_datetime truth = {sizeof(sunlit_datetime), 2024, 6, 21, hours[hi], 30, 0.0, -6.0};
            sunlit_sun_position pos;
            sunlit_sun_position_init(&pos);
            sunlit_sun_position_compute(&solar, &truth, &pos);
            sunlit_sky_render_params rp;
            sunlit_sky_render_params_init(&rp);
            rp.width = widths[wi];
            rp.sun_elevation_deg = pos.elevation_deg;
            rp.sun_azimuth_deg = pos.azimuth_deg;
            rp.hdri_rotation_deg = 20.0;
            rp.day_of_year = 173;
            sunlit_image *full = NULL;
            sunlit_daylight daylight;
            sunlit_daylight_init(&daylight);
            if (sunlit_sky_render(&rp, &full, NULL, &daylight))
                return 1;
            sunlit_image *map = underestimate(full);
            sunlit_extraction *ex = NULL;
            if (!map || sunlit_detect(map, NULL, &ex))
                return 1;
            double e_dn = daylight.e_direct_normal_lx;

            sunlit_compensation_params cp;
            sunlit_compensation_params_init(&cp);
            cp.ratio_mode = SUNLIT_RATIO_IES;
            cp.day_of_year = 173;
            sunlit_compensation c;
            sunlit_compensation_init(&c);
            double t0 = now_s();
            sunlit_status s1 = sunlit_correct_compensate(map, ex, &cp, &c);
            double t1 = now_s();

            sunlit_reconstruction_params rcp;
            sunlit_reconstruction_params_init(&rcp);
            sunlit_datetime given = truth;
            given.hour += 1;
            sunlit_sun_fit_params fp;
            sunlit_sun_fit_params_init(&fp);
            fp.hdri_azimuth_deg = 25.0;
            fp.fit_time = fp.fit_azimuth = 1;
            sunlit_reconstruction r;
            sunlit_reconstruction_init(&r);
            sunlit_sun_fit rfit;
            sunlit_sun_fit_init(&rfit);
            double t2 = now_s();
            sunlit_status s2 = sunlit_correct_reconstruct(map, ex, &solar, &given, &fp, &rcp, &r,
                                                          &rfit, NULL);
            double t3 = now_s();

            sunlit_source sun;
            sunlit_source_init(&sun);
            sunlit_extraction_source(ex, 0, &sun);
            int reps = 200;
            sunlit_sun_fit fit;
            sunlit_sun_fit_init(&fit);
            double t4 = now_s();
            for (int i = 0; i < reps; ++i)
                sunlit_correct_fit_sun(&solar, &given, &fp, sun.direction, &fit);
            double t5 = now_s();

            double jd_truth = 0;
            sunlit_datetime_to_julian_day(&truth, &jd_truth);
            printf("%-6d %-6.2f %-8.1f %-10.1f %-10.3f %-10.3f %-10.3f %-10.4f %-9.0f %-9.3f%s\n",
                   widths[wi], pos.elevation_deg, (t1 - t0) * 1e3, (t3 - t2) * 1e3,
                   s1 ? NAN : 100.0 * (c.sun_flux_corrected_lx / e_dn - 1.0),
                   s2 ? NAN : 100.0 * (r.sun_flux_corrected_lx / e_dn - 1.0),
                   s2 ? NAN : (rfit.julian_day - jd_truth) * 1440.0,
                   s2 ? NAN : rfit.hdri_azimuth_deg - 20.0, (t5 - t4) / reps * 1e6,
                   s2 ? NAN : 100.0 * (r.nits_per_unit - 1.0),
                   s1 || s2 ? "  (a call failed)" : "");
            sunlit_extraction_destroy(ex);
            sunlit_image_destroy(map);
            sunlit_image_destroy(full);
        }
    }
    return 0;
}
