/*
 * sun_fit.c — the model sun of the paper's second correction (section 4,
 * "reconstruction") fitted to the detected one.
 *
 * The model sun is NREL SPA's (Reda & Andreas 2004, module solar) apparent
 * position, refraction included, since a photograph shows the refracted
 * sun. A panorama's rotation about Z changes azimuths only, so the two
 * unknowns separate: the time is fixed by the elevation alone (the sun
 * reaches a given elevation twice a day, morning and afternoon, and the
 * root nearest the given time is taken), then the rotation is the
 * difference of the azimuths. The elevation is sampled every 5 minutes
 * over the window (the sun's elevation changes by at most 0.25 deg a
 * minute, 360 deg a day, so no root pair is missed unless the two are
 * closer than 5 minutes, i.e. within seconds of arc of the culmination,
 * which the tolerance below handles), and each bracketed root is refined
 * by bisection to 1e-9 day (86 microseconds).
 */
#include "correct.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Sampling step of the elevation, days (5 minutes). */
#define SAMPLE_STEP_DAYS (5.0 / 1440.0)
/* Bisection stops below this bracket, days. */
#define ROOT_TOLERANCE_DAYS 1e-9
/* Within this angle of the zenith, degrees, the azimuth is undefined: at
 * 0.01 deg the azimuth of a 0.27 deg-radius sun is already meaningless. */
#define ZENITH_CAP_DEG 89.99

void sunlit_sun_fit_params_init(sunlit_sun_fit_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->window_hours = 12.0;
    params->elevation_tolerance_deg = 0.5;
}

static sunlit_status model_elevation(const sunlit_solar_params *solar, double jd,
                                     double *elevation)
{
    sunlit_sun_position pos;
    sunlit_sun_position_init(&pos);
    sunlit_status status = sunlit_sun_position_at_julian_day(solar, jd, &pos);
    if (status == SUNLIT_OK)
        *elevation = pos.elevation_deg;
    return status;
}

/* Golden-section search of the extremum of the elevation in [a, b]; sign
 * +1 for the maximum, -1 for the minimum. */
static sunlit_status refine_extremum(const sunlit_solar_params *solar, double a, double b,
                                     double sign, double *jd_best, double *value_best)
{
    const double g = 0.6180339887498949; /* (sqrt 5 - 1) / 2 */
    double c = b - g * (b - a), d = a + g * (b - a), fc, fd;
    sunlit_status status = model_elevation(solar, c, &fc);
    if (status == SUNLIT_OK)
        status = model_elevation(solar, d, &fd);
    for (int it = 0; status == SUNLIT_OK && it < 60 && b - a > ROOT_TOLERANCE_DAYS; ++it) {
        if (sign * fc > sign * fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            status = model_elevation(solar, c, &fc);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            status = model_elevation(solar, d, &fd);
        }
    }
    if (status != SUNLIT_OK)
        return status;
    *jd_best = sign * fc > sign * fd ? c : d;
    *value_best = sign * fc > sign * fd ? fc : fd;
    return SUNLIT_OK;
}

typedef struct time_fit {
    double jd;
    int solutions;
    double max_elevation, min_elevation;
} time_fit;

/* The Julian day nearest jd0 within the window at which the model's
 * elevation equals `target`. */
static sunlit_status fit_time(const sunlit_solar_params *solar, const sunlit_sun_fit_params *p,
                              double jd0, double target, time_fit *out)
{
    double half = p->window_hours / 24.0;
    int steps = (int)ceil(2.0 * half / SAMPLE_STEP_DAYS);
    double step = 2.0 * half / steps;
    double *values = sunlit__alloc_array((size_t)steps + 1, sizeof *values, "sun fit samples");
    if (!values)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    sunlit_status status = SUNLIT_OK;
    int i_max = 0, i_min = 0;
    for (int i = 0; i <= steps && status == SUNLIT_OK; ++i) {
        status = model_elevation(solar, jd0 - half + i * step, &values[i]);
        if (status == SUNLIT_OK) {
            if (values[i] > values[i_max])
                i_max = i;
            if (values[i] < values[i_min])
                i_min = i;
        }
    }
    if (status != SUNLIT_OK) {
        free(values);
        return status;
    }

    /* Extremes refined between their neighbouring samples. */
    double jd_max = jd0, jd_min = jd0;
    double lo = jd0 - half + (i_max > 0 ? i_max - 1 : 0) * step;
    double hi = jd0 - half + (i_max < steps ? i_max + 1 : steps) * step;
    status = refine_extremum(solar, lo, hi, +1.0, &jd_max, &out->max_elevation);
    if (status == SUNLIT_OK) {
        if (out->max_elevation < values[i_max]) {
            out->max_elevation = values[i_max];
            jd_max = jd0 - half + i_max * step;
        }
        lo = jd0 - half + (i_min > 0 ? i_min - 1 : 0) * step;
        hi = jd0 - half + (i_min < steps ? i_min + 1 : steps) * step;
        status = refine_extremum(solar, lo, hi, -1.0, &jd_min, &out->min_elevation);
    }
    if (status == SUNLIT_OK && out->min_elevation > values[i_min]) {
        out->min_elevation = values[i_min];
        jd_min = jd0 - half + i_min * step;
    }
    if (status != SUNLIT_OK) {
        free(values);
        return status;
    }

    int solutions = 0;
    double best = NAN;
    for (int i = 0; i < steps && status == SUNLIT_OK; ++i) {
        double fa = values[i] - target, fb = values[i + 1] - target;
        double a = jd0 - half + i * step, b = a + step;
        if (fa == 0.0) {
            /* A sample on the root; counted once (not again as fb). */
        } else if (fb == 0.0) {
            a = b;
        } else if ((fa < 0.0) == (fb < 0.0)) {
            continue;
        } else {
            while (b - a > ROOT_TOLERANCE_DAYS && status == SUNLIT_OK) {
                double mid = 0.5 * (a + b), fm = 0.0;
                status = model_elevation(solar, mid, &fm);
                fm -= target;
                if ((fm < 0.0) == (fa < 0.0)) {
                    a = mid;
                    fa = fm;
                } else {
                    b = mid;
                }
            }
            a = 0.5 * (a + b);
        }
        ++solutions;
        if (isnan(best) || fabs(a - jd0) < fabs(best - jd0))
            best = a;
    }
    free(values);
    if (status != SUNLIT_OK)
        return status;

    out->solutions = solutions;
    if (solutions > 0) {
        out->jd = best;
        return SUNLIT_OK;
    }
    /* No crossing: a detected sun a little above the culmination (or below
     * the lowest point of a polar day) is matched at the extremum. */
    if (target > out->max_elevation && target - out->max_elevation <= p->elevation_tolerance_deg) {
        out->jd = jd_max;
        return SUNLIT_OK;
    }
    if (target < out->min_elevation && out->min_elevation - target <= p->elevation_tolerance_deg) {
        out->jd = jd_min;
        return SUNLIT_OK;
    }
    return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                        "sunlit_correct_fit_sun: the model sun never reaches the detected "
                        "elevation %.3f deg at latitude %.4f, longitude %.4f within %.1f h of "
                        "the given time: its elevation stays between %.3f and %.3f deg "
                        "(highest %.3f deg)%s",
                        target, solar->latitude_deg, solar->longitude_deg, p->window_hours,
                        out->min_elevation, out->max_elevation, out->max_elevation,
                        out->max_elevation < 0.0 ? "; the sun stays below the horizon (polar "
                                                   "night)"
                                                 : "");
}

static sunlit_status check_params(const sunlit_sun_fit_params *p, const double dir[3])
{
    double n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!isfinite(n) || n == 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_fit_sun: the detected direction (%g, %g, %g) is "
                            "zero or not finite",
                            dir[0], dir[1], dir[2]);
    if (!isfinite(p->hdri_azimuth_deg))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_fit_sun: hdri_azimuth_deg is not finite");
    if (!(p->window_hours > 0.0 && p->window_hours <= 24.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_fit_sun: window_hours %g is outside (0, 24]",
                            p->window_hours);
    if (!(p->elevation_tolerance_deg >= 0.0 && p->elevation_tolerance_deg <= 90.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_fit_sun: elevation_tolerance_deg %g is outside "
                            "[0, 90]",
                            p->elevation_tolerance_deg);
    return SUNLIT_OK;
}

/* The local date number: the Julian day shifted so it is integral at the
 * clock's midnight (JD 0 is noon UT, hence the 0.5). */
static double local_day_number(double jd, double utc_offset_hours)
{
    return floor(jd + 0.5 + utc_offset_hours / 24.0);
}

sunlit_status sunlit__correct_fit_sun(const sunlit_solar_params *solar,
                                      const sunlit_datetime *time,
                                      const sunlit_sun_fit_params *params,
                                      const double detected_direction[3], sunlit_sun_fit *out)
{
    if (!detected_direction)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_fit_sun: the detected direction is NULL");
    sunlit_status status = check_params(params, detected_direction);
    if (status != SUNLIT_OK)
        return status;
    double jd0;
    status = sunlit_datetime_to_julian_day(time, &jd0);
    if (status != SUNLIT_OK)
        return status;

    sunlit_sun_fit r;
    sunlit_sun_fit_init(&r);
    double n = sqrt(detected_direction[0] * detected_direction[0] +
                    detected_direction[1] * detected_direction[1] +
                    detected_direction[2] * detected_direction[2]);
    double image_dir[3] = {detected_direction[0] / n, detected_direction[1] / n,
                           detected_direction[2] / n};
    sunlit_direction_to_elevation_azimuth(image_dir, &r.detected_elevation_deg,
                                          &r.detected_azimuth_image_deg);

    /* Before the fit: the given time and rotation. */
    sunlit_sun_position given;
    sunlit_sun_position_init(&given);
    status = sunlit_sun_position_at_julian_day(solar, jd0, &given);
    if (status != SUNLIT_OK)
        return status;
    double model_dir[3], world_dir[3];
    sunlit_elevation_azimuth_to_direction(given.elevation_deg, given.azimuth_deg, model_dir);
    sunlit__correct_rotate_z(image_dir, -params->hdri_azimuth_deg, world_dir);
    r.residual_before_deg = sunlit__correct_angle_deg(model_dir, world_dir);

    double jd = jd0;
    if (params->fit_time) {
        time_fit tf;
        status = fit_time(solar, params, jd0, r.detected_elevation_deg, &tf);
        if (status != SUNLIT_OK)
            return status;
        jd = tf.jd;
        r.solutions = tf.solutions;
        r.window_max_elevation_deg = tf.max_elevation;
        r.window_min_elevation_deg = tf.min_elevation;
    } else {
        r.window_max_elevation_deg = r.window_min_elevation_deg = given.elevation_deg;
        r.solutions = 1;
    }
    sunlit_sun_position sun;
    sunlit_sun_position_init(&sun);
    status = sunlit_sun_position_at_julian_day(solar, jd, &sun);
    if (status != SUNLIT_OK)
        return status;
    /* The clock time is not kept (callers derive it from julian_day with
     * the same call), but a time that cannot be written is still refused. */
    sunlit_datetime fitted;
    sunlit_datetime_init(&fitted);
    status = sunlit_datetime_from_julian_day(jd, time->utc_offset_hours, &fitted);
    if (status != SUNLIT_OK)
        return status;
    r.model_elevation_deg = sun.elevation_deg;
    r.model_azimuth_deg = sun.azimuth_deg;
    r.julian_day = jd;
    r.time_shift_minutes = (jd - jd0) * 1440.0;
    r.day_shift = (int)(local_day_number(jd, time->utc_offset_hours) -
                        local_day_number(jd0, time->utc_offset_hours));

    r.azimuth_defined =
        r.detected_elevation_deg < ZENITH_CAP_DEG && sun.elevation_deg < ZENITH_CAP_DEG;
    r.hdri_azimuth_deg = sunlit__correct_wrap_deg(params->hdri_azimuth_deg);
    if (params->fit_azimuth && r.azimuth_defined)
        r.hdri_azimuth_deg =
            sunlit__correct_wrap_deg(sun.azimuth_deg - r.detected_azimuth_image_deg);
    r.detected_azimuth_world_deg = fmod(r.detected_azimuth_image_deg + r.hdri_azimuth_deg, 360.0);
    if (r.detected_azimuth_world_deg < 0.0)
        r.detected_azimuth_world_deg += 360.0;
    if (r.detected_azimuth_world_deg >= 360.0)
        r.detected_azimuth_world_deg = 0.0;

    sunlit_elevation_azimuth_to_direction(sun.elevation_deg, sun.azimuth_deg, model_dir);
    sunlit__correct_rotate_z(image_dir, -r.hdri_azimuth_deg, world_dir);
    r.residual_deg = sunlit__correct_angle_deg(model_dir, world_dir);
    return SUNLIT__STRUCT_OUT(sunlit_sun_fit, out, &r, "sunlit_correct_fit_sun");
}

sunlit_status sunlit_correct_fit_sun(const sunlit_solar_params *solar,
                                     const sunlit_datetime *time,
                                     const sunlit_sun_fit_params *params,
                                     const double detected_direction[3], sunlit_sun_fit *out)
{
    const char *f = "sunlit_correct_fit_sun";
    sunlit_solar_params s;
    sunlit_datetime t;
    sunlit_sun_fit_params p;
    sunlit_sun_fit_params_init(&p);
    sunlit_status status = sunlit__correct_fit_inputs(solar, time, params, &s, &t, &p, f);
    if (status == SUNLIT_OK)
        status = SUNLIT__STRUCT_CHECK(sunlit_sun_fit, out, f);
    if (status != SUNLIT_OK)
        return status;
    return sunlit__correct_fit_sun(&s, &t, &p, detected_direction, out);
}

sunlit_status sunlit__correct_fit_inputs(const sunlit_solar_params *solar,
                                         const sunlit_datetime *time,
                                         const sunlit_sun_fit_params *params,
                                         sunlit_solar_params *solar_local,
                                         sunlit_datetime *time_local,
                                         sunlit_sun_fit_params *params_local,
                                         const char *function)
{
    sunlit_status status = sunlit__solar_params_in(solar, solar_local, function);
    if (status == SUNLIT_OK)
        status = sunlit__datetime_in(time, time_local, function);
    sunlit_sun_fit_params_init(params_local);
    if (status == SUNLIT_OK && params)
        status = SUNLIT__STRUCT_IN(sunlit_sun_fit_params, params_local, params, function);
    return status;
}

void sunlit_sun_fit_init(sunlit_sun_fit *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
