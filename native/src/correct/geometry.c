/*
 * geometry.c — the small geometry the corrections share: angles between
 * directions, the panorama's rotation about Z, a source's figures at a new
 * nits_per_unit, and the day of the year for the IES eccentricity factor.
 */
#include "correct.h"

#include <math.h>

double sunlit__correct_angle_deg(const double a[3], const double b[3])
{
    double cx = a[1] * b[2] - a[2] * b[1];
    double cy = a[2] * b[0] - a[0] * b[2];
    double cz = a[0] * b[1] - a[1] * b[0];
    double cross = sqrt(cx * cx + cy * cy + cz * cz);
    double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return atan2(cross, dot) / SUNLIT__DEG;
}

void sunlit__correct_rotate_z(const double in[3], double angle_deg, double out[3])
{
    double c = cos(angle_deg * SUNLIT__DEG), s = sin(angle_deg * SUNLIT__DEG);
    double x = in[0], y = in[1], z = in[2];
    out[0] = c * x - s * y;
    out[1] = s * x + c * y;
    out[2] = z;
}

double sunlit__correct_wrap_deg(double angle_deg)
{
    double a = fmod(angle_deg, 360.0);
    if (a <= -180.0)
        a += 360.0;
    else if (a > 180.0)
        a -= 360.0;
    return a;
}

double sunlit__correct_source_luminance(const sunlit_source *source)
{
    return sunlit__luminance_d(source->irradiance_rgb);
}

double sunlit__correct_source_rescale(const sunlit_source *source, double nits)
{
    /* illuminance_normal_lx = luminance(irradiance_rgb) * nits at detection,
     * so the detection's nits_per_unit is their quotient. */
    double y = sunlit__correct_source_luminance(source);
    if (!(y > 0.0) || !(source->illuminance_normal_lx > 0.0))
        return 1.0;
    double nits_at_detection = source->illuminance_normal_lx / y;
    return nits / nits_at_detection;
}

int sunlit__correct_near_source(const sunlit_extraction *extraction, const double dir[3],
                                double margin_deg)
{
    int n = sunlit_extraction_source_count(extraction);
    for (int i = 0; i < n; ++i) {
        sunlit_source s;
        sunlit_source_init(&s);
        if (sunlit_extraction_source(extraction, i, &s) != SUNLIT_OK)
            continue;
        if (sunlit__correct_angle_deg(dir, s.direction) < s.angular_radius_deg + margin_deg)
            return 1;
    }
    return 0;
}

int sunlit__correct_day_of_year(const sunlit_datetime *time)
{
    /* Cumulative days before each month of a common year; the Gregorian
     * leap rule (divisible by 4, centuries only when divisible by 400) adds
     * 29 February. Dates before 1582-10-15 follow the Julian rule, as in
     * SPA, where every fourth year is a leap year. */
    static const int before_month[12] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};
    int y = time->year, m = time->month;
    if (m < 1 || m > 12)
        return 0;
    int gregorian = y > 1582 || (y == 1582 && (m > 10 || (m == 10 && time->day >= 15)));
    int leap = gregorian ? ((y % 4 == 0 && y % 100 != 0) || y % 400 == 0) : (y % 4 == 0);
    return before_month[m - 1] + time->day + (leap && m > 2 ? 1 : 0);
}

sunlit_status sunlit__correct_sun_index(const sunlit_extraction *extraction, int requested,
                                        const char *function, int *index)
{
    int count = sunlit_extraction_source_count(extraction);
    if (count <= 0)
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "%s: no source was detected, so there is no sun to correct",
                            function);
    if (requested >= count || requested < -1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sun_index %d is outside -1..%d", function, requested,
                            count - 1);
    *index = requested >= 0 ? requested : 0;
    for (int i = 0; requested < 0 && i < count; ++i) {
        sunlit_source source;
        sunlit_source_init(&source);
        if (sunlit_extraction_source(extraction, i, &source) == SUNLIT_OK && source.is_sun) {
            *index = i;
            break;
        }
    }
    return SUNLIT_OK;
}
