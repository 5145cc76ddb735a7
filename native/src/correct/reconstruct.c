/*
 * reconstruct.c — the paper's second correction (section 4,
 * "reconstruction"): the sun's flux from a physical model instead of the
 * photograph.
 *
 *   1. The model sun (NREL SPA) for the place and time, fitted to the
 *      detected sun if asked (sun_fit.c).
 *   2. The CIE sky type: given, or the best fitting one (sky_fit.c).
 *   3. Absolute level: the IES clear or partly cloudy sky illuminance E_kh
 *      for the model sun's elevation (IES RP-21 1984) fixes the CIE sky's
 *      zenith luminance L_z = E_kh / integral of (L/L_z) cos(theta) d(omega)
 *      (sunlit_cie_zenith_luminance), so the model's luminance at the
 *      user's open-sky pixel is L_z (L/L_z)(pixel) cd/m^2. Its quotient by
 *      the map's value there is the map's nits_per_unit.
 *   4. The sun: measured E_n = the detected irradiance's luminance times
 *      that nits_per_unit; reconstructed E_n = the IES direct normal
 *      illuminance E_dn = E_xn exp(-c m) (Kasten & Young 1989 air mass).
 *      The paper's example: 8916 lx measured, 70060 lx reconstructed.
 */
#include "correct.h"

#include <math.h>
#include <string.h>

void sunlit_reconstruction_params_init(sunlit_reconstruction_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->sky_u = -1.0;
    params->sky_v = -1.0;
    params->sky_radius_deg = 1.0;
    params->cie_type = 0;
    params->condition = SUNLIT_SKY_CLEAR;
    params->sun_index = -1; /* the sun detection marked, else the brightest */
    params->min_sun_distance_deg = 10.0;
    params->min_sky_elevation_deg = 2.0;
    params->force = 0;
}

static sunlit_status check_params(const sunlit_reconstruction_params *p)
{
    const char *f = "sunlit_correct_reconstruct";
    if (p->sky_u >= 0.0 && !(p->sky_u <= 1.0 && p->sky_v >= 0.0 && p->sky_v <= 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sky pixel (%g, %g) is outside [0, 1] x [0, 1] (u, v with v = 0 "
                            "the top edge)",
                            f, p->sky_u, p->sky_v);
    if (isnan(p->sky_u) || isnan(p->sky_v))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: sky pixel is NaN", f);
    if (p->force != 0 && p->force != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: force %d is neither 0 nor 1", f,
                            p->force);
    if (!(p->sky_radius_deg > 0.0 && p->sky_radius_deg <= 10.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sky_radius_deg %g is outside (0, 10]", f, p->sky_radius_deg);
    if (p->cie_type < 0 || p->cie_type > SUNLIT_CIE_SKY_TYPE_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: CIE type %d is outside 1..15 (0 = best fitting)", f,
                            p->cie_type);
    if (p->condition != SUNLIT_SKY_CLEAR && p->condition != SUNLIT_SKY_PARTLY_CLOUDY)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sky condition %d has no sun (use clear or partly cloudy)", f,
                            (int)p->condition);
    if (!(p->min_sun_distance_deg >= 0.0 && p->min_sun_distance_deg <= 90.0) ||
        !(p->min_sky_elevation_deg >= 0.0 && p->min_sky_elevation_deg < 90.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: min_sun_distance_deg %g must be in [0, 90] and "
                            "min_sky_elevation_deg %g in [0, 90)",
                            f, p->min_sun_distance_deg, p->min_sky_elevation_deg);
    return SUNLIT_OK;
}

/* Everything after the residual exists; split out so every failure path
 * frees it in one place. */
static sunlit_status reconstruct_on_residual(const sunlit_image *map,
                                             const sunlit_extraction *extraction,
                                             const sunlit_reconstruction_params *p,
                                             const sunlit_source *sun,
                                             const sunlit_image *residual,
                                             const sunlit_datetime *time,
                                             const sunlit_sun_fit *fit,
                                             sunlit_reconstruction *r,
                                             sunlit_daylight *daylight)
{
    const char *f = "sunlit_correct_reconstruct";
    /* The model sun in the panorama's own frame: image azimuth = world
     * azimuth - HDRI azimuth. */
    double sun_elevation = fit->model_elevation_deg;
    double sun_azimuth_image = fmod(fit->model_azimuth_deg - fit->hdri_azimuth_deg, 360.0);
    if (sun_azimuth_image < 0.0)
        sun_azimuth_image += 360.0;
    if (!(sun_elevation > 0.0))
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "%s: the model sun is at %.3f deg elevation at the time used, at or "
                            "below the horizon, where the IES formulas give no daylight to "
                            "calibrate with",
                            f, sun_elevation);

    sunlit__sky_sample sample;
    sunlit_sky_type_fit type_fit;
    int have_fit = 0;
    sunlit_status status = sunlit__sky_sample_collect(residual, extraction, &sample);
    if (status == SUNLIT_OK) {
        status = sunlit__sky_type_fit_sample(&sample, sun_elevation, sun_azimuth_image,
                                             &type_fit);
        have_fit = status == SUNLIT_OK;
        if (!have_fit)
            sunlit__sky_sample_free(&sample);
    }
    /* Without a usable open sky the type must be given and the pixel too. */
    if (!have_fit && (p->cie_type == 0 || p->sky_u < 0.0))
        return status;
    r->cie_type = p->cie_type ? p->cie_type : type_fit.best_type;
    r->cie_rms_log_error = 0.0;
    if (have_fit) {
        /* Over the whole sample about the open sky's k, not over the kept
         * pixels alone (whose RMS is below the fit's tolerance by
         * construction): a sky no type describes must still be reported.
         * Smooth obstacles count too, so a street of smooth walls reads as
         * a poor fit as well as an obstructed sky. */
        r->cie_rms_log_error =
            sunlit__sky_sample_rms(&sample, r->cie_type,
                                   type_fit.zenith_map_value[r->cie_type - 1], sun_elevation,
                                   sun_azimuth_image);
        r->open_sky_fraction =
            sunlit__open_sky_fraction(&sample, r->cie_type,
                                      type_fit.zenith_map_value[r->cie_type - 1],
                                      sun_elevation, sun_azimuth_image);
        sunlit__sky_sample_free(&sample);
        if (r->cie_rms_log_error > SUNLIT_CORRECT_POOR_FIT_RMS_LOG)
            r->warnings |= SUNLIT_CORRECT_WARN_POOR_SKY_FIT;
    } else {
        r->open_sky_fraction = -1.0;
    }
    if (r->open_sky_fraction < SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION)
        r->warnings |= SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED;

    double sky_dir[3];
    if (p->sky_u < 0.0) {
        sunlit_sky_pixel best;
        int found = 0, fell_back = 0;
        status = sunlit__suggest_on_residual(residual, extraction, r->cie_type,
                                             type_fit.zenith_map_value[r->cie_type - 1],
                                             sun_elevation, sun_azimuth_image, &best, 1, &found,
                                             1, &fell_back);
        if (status != SUNLIT_OK)
            return status;
        if (fell_back)
            r->warnings |= SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN;
        r->sky_u = best.u;
        r->sky_v = best.v;
    } else {
        r->sky_u = p->sky_u;
        r->sky_v = p->sky_v;
    }
    sunlit_equirect_direction(r->sky_u, r->sky_v, sky_dir);
    double sky_azimuth;
    sunlit_direction_to_elevation_azimuth(sky_dir, &r->sky_elevation_deg, &sky_azimuth);
    r->sky_sun_distance_deg = sunlit__correct_angle_deg(sky_dir, sun->direction);
    if (r->sky_elevation_deg < p->min_sky_elevation_deg)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sky pixel (%.4f, %.4f) is at %.2f deg elevation, below the "
                            "%.2f deg minimum: at the horizon the ground, obstacles and the "
                            "model's steep gradation make it a poor calibration; pick open sky "
                            "higher up",
                            f, r->sky_u, r->sky_v, r->sky_elevation_deg,
                            p->min_sky_elevation_deg);
    if (r->sky_sun_distance_deg < p->min_sun_distance_deg)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sky pixel (%.4f, %.4f) is %.2f deg from the sun, nearer than "
                            "the %.2f deg minimum: the aureole changes too fast there and holds "
                            "the detection's fill; pick open sky farther away",
                            f, r->sky_u, r->sky_v, r->sky_sun_distance_deg,
                            p->min_sun_distance_deg);

    double map_mean, rel_mean, spread, valid;
    if (sunlit__sky_neighbourhood(residual, sky_dir, p->sky_radius_deg, r->cie_type,
                                  sun_elevation, sun_azimuth_image, &map_mean, &rel_mean,
                                  &spread, &valid) ||
        !(map_mean > 0.0))
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "%s: the %.2f deg neighbourhood of sky pixel (%.4f, %.4f) has no "
                            "positive, finite pixel to calibrate with",
                            f, p->sky_radius_deg, r->sky_u, r->sky_v);
    r->sky_relative_luminance = rel_mean;
    r->sky_map_value = map_mean;
    r->sky_pixel_texture = spread;
    if (have_fit) {
        double k = type_fit.zenith_map_value[r->cie_type - 1];
        r->sky_pixel_log_error = fabs(log(map_mean / (k * rel_mean)));
        if (!sunlit__sky_patch_qualifies(map_mean, rel_mean, spread, valid, k))
            r->warnings |= SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN;
    } else if (!(spread <= SUNLIT__SKY_MAX_TEXTURE) || !(valid >= 0.9)) {
        r->warnings |= SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN;
    }

    /* The fitted instant's local date, on the given clock. */
    sunlit_datetime fitted;
    sunlit_datetime_init(&fitted);
    status = sunlit_datetime_from_julian_day(fit->julian_day, time->utc_offset_hours, &fitted);
    if (status != SUNLIT_OK)
        return status;
    r->day_of_year = sunlit__correct_day_of_year(&fitted);
    status = sunlit_daylight_compute(sun_elevation, r->day_of_year, p->condition, daylight);
    if (status != SUNLIT_OK)
        return status;
    status = sunlit_cie_zenith_luminance(r->cie_type, sun_elevation,
                                         daylight->e_sky_horizontal_lx,
                                         &r->zenith_luminance_nits);
    if (status != SUNLIT_OK)
        return status;
    r->sky_model_nits = r->zenith_luminance_nits * rel_mean;
    r->nits_per_unit_before = sunlit_image_nits_per_unit(map, NULL);
    r->nits_per_unit = r->sky_model_nits / map_mean;
    if (!(r->nits_per_unit > 0.0) || !isfinite(r->nits_per_unit))
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "%s: the calibration gives nits_per_unit %g (model %g cd/m^2 over "
                            "map value %g)",
                            f, r->nits_per_unit, r->sky_model_nits, map_mean);

    double rescale = sunlit__correct_source_rescale(sun, r->nits_per_unit);
    r->sun_flux_measured_lx = sunlit__correct_source_luminance(sun) * r->nits_per_unit;
    r->sun_illuminance_h_measured_lx = sun->illuminance_h_lx * rescale;
    r->sun_flux_corrected_lx = daylight->e_direct_normal_lx;
    r->sun_illuminance_h_corrected_lx = daylight->e_direct_horizontal_lx;
    r->sky_illuminance_h_model_lx = daylight->e_sky_horizontal_lx;

    sunlit_analysis analysis;
    sunlit_analysis_init(&analysis);
    status = sunlit_analyze(map, extraction, &analysis);
    if (status != SUNLIT_OK)
        return status;
    r->sky_illuminance_h_measured_lx =
        analysis.sky_illuminance_h * r->nits_per_unit / analysis.nits_per_unit;
    if (!(r->sun_flux_measured_lx > 0.0))
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "%s: the detected sun carries no light (E_n = %g lx), so no scale "
                            "brings it to the model",
                            f, r->sun_flux_measured_lx);
    r->scale_model = r->sun_flux_corrected_lx / r->sun_flux_measured_lx;
    r->scale = r->scale_model;
    r->sun_clipped = sun->clipped;

    /* Physical bounds. No sun outshines the top of the atmosphere: above
     * E_xn for the date the calibration must be wrong, most likely a sky
     * pixel on a facade or foliage darker than the sky it stands for. */
    if (r->sun_flux_measured_lx > daylight->e_extraterrestrial_lx)
        r->warnings |= SUNLIT_CORRECT_WARN_SUN_ABOVE_EXTRATERRESTRIAL;
    /* A clipped sun's energy is a lower bound: the truth is more, so a
     * scale below 1 can only come from a wrong calibration. */
    if (sun->clipped) {
        r->warnings |= SUNLIT_CORRECT_WARN_CLIPPED_SUN;
        if (r->scale < 1.0) {
            r->warnings |= SUNLIT_CORRECT_WARN_CLIPPED_NOT_SCALED_DOWN;
            r->scale = 1.0;
            r->sun_flux_corrected_lx = r->sun_flux_measured_lx;
            r->sun_illuminance_h_corrected_lx = r->sun_illuminance_h_measured_lx;
        }
    }
    return SUNLIT_OK;
}

sunlit_status sunlit_correct_reconstruct(const sunlit_image *map,
                                         const sunlit_extraction *extraction,
                                         const sunlit_solar_params *solar,
                                         const sunlit_datetime *time,
                                         const sunlit_sun_fit_params *fit_params,
                                         const sunlit_reconstruction_params *params,
                                         sunlit_reconstruction *out, sunlit_sun_fit *fit,
                                         sunlit_daylight *daylight)
{
    const char *f = "sunlit_correct_reconstruct";
    if (!map || !extraction)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL map or extraction", f);
    /* Every input read and every output's size checked before any work, so
     * the outputs are written all together or not at all. */
    sunlit_solar_params s;
    sunlit_datetime t;
    sunlit_sun_fit_params fp;
    sunlit_status status = sunlit__correct_fit_inputs(solar, time, fit_params, &s, &t, &fp, f);
    sunlit_reconstruction_params p;
    sunlit_reconstruction_params_init(&p);
    if (status == SUNLIT_OK && params)
        status = SUNLIT__STRUCT_IN(sunlit_reconstruction_params, &p, params, f);
    if (status == SUNLIT_OK)
        status = SUNLIT__STRUCT_CHECK(sunlit_reconstruction, out, f);
    if (status == SUNLIT_OK && fit)
        status = SUNLIT__STRUCT_CHECK(sunlit_sun_fit, fit, f);
    if (status == SUNLIT_OK && daylight)
        status = SUNLIT__STRUCT_CHECK(sunlit_daylight, daylight, f);
    if (status == SUNLIT_OK)
        status = check_params(&p);
    if (status != SUNLIT_OK)
        return status;
    int sun_index = 0;
    status = sunlit__correct_sun_index(extraction, p.sun_index, "sunlit_correct_reconstruct",
                                       &sun_index);
    if (status != SUNLIT_OK)
        return status;
    sunlit_source sun;
    sunlit_source_init(&sun);
    status = sunlit_extraction_source(extraction, sun_index, &sun);
    if (status != SUNLIT_OK)
        return status;

    /* The model's premise is a daylight sky with its sun (sunlit.h,
     * sunlit_classify_scene): anything else keeps its sources as measured
     * unless forced, and a model with no answer for it (a lamp the sun
     * never reaches, a night) is then no failure. */
    sunlit_scene_class scene;
    int daylight_sun = sunlit__correct_premise_holds(map, extraction, &sun, &scene, &status);
    if (status != SUNLIT_OK)
        return status;
    int applies = daylight_sun || p.force;

    sunlit_reconstruction r;
    sunlit_reconstruction_init(&r);
    r.sun_index = sun_index;
    sunlit_sun_fit sun_fit;
    sunlit_sun_fit_init(&sun_fit);
    sunlit_daylight levels;
    sunlit_daylight_init(&levels);
    status = sunlit__correct_fit_sun(&s, &t, &fp, sun.direction, &sun_fit);
    if (status == SUNLIT_OK) {
        sunlit_image *residual = NULL;
        status = sunlit_extraction_residual(extraction, map, &residual);
        if (status != SUNLIT_OK)
            return status;
        status = reconstruct_on_residual(map, extraction, &p, &sun, residual, &t, &sun_fit, &r,
                                         &levels);
        sunlit_image_destroy(residual);
    }
    if (status == SUNLIT_ERROR_NO_SOLUTION && !applies) {
        /* Kept as measured: the map's own scale and the detected sun's
         * flux, the model's ask unknown (0). */
        double nits = sunlit_image_nits_per_unit(map, NULL);
        r.nits_per_unit_before = r.nits_per_unit = nits;
        r.sun_flux_measured_lx = sunlit__correct_source_luminance(&sun) * nits;
        r.sun_illuminance_h_measured_lx =
            sun.illuminance_h_lx * sunlit__correct_source_rescale(&sun, nits);
        r.scale_model = 0.0;
        r.sun_clipped = sun.clipped;
        status = SUNLIT_OK;
    }
    if (status != SUNLIT_OK)
        return status;
    r.scene_kind = scene.kind;
    r.scene_confidence = scene.confidence;
    r.sun_position_mismatch_deg = sun_fit.residual_before_deg;
    if (sun_fit.residual_before_deg > SUNLIT_CORRECT_SUN_MISMATCH_DEG)
        r.warnings |= SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH;
    if (!daylight_sun)
        r.warnings |= SUNLIT_CORRECT_WARN_NOT_DAYLIGHT;
    if (!applies) {
        r.scale = 1.0;
        r.sun_flux_corrected_lx = r.sun_flux_measured_lx;
        r.sun_illuminance_h_corrected_lx = r.sun_illuminance_h_measured_lx;
    }
    /* The sizes were checked above: these copies cannot fail. */
    if (fit)
        SUNLIT__STRUCT_OUT(sunlit_sun_fit, fit, &sun_fit, f);
    if (daylight)
        SUNLIT__STRUCT_OUT(sunlit_daylight, daylight, &levels, f);
    return SUNLIT__STRUCT_OUT(sunlit_reconstruction, out, &r, f);
}

void sunlit_reconstruction_init(sunlit_reconstruction *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
