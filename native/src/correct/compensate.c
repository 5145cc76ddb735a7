/*
 * compensate.c — the paper's first correction (section 4, "compensation"):
 * the sources are scaled so that their horizontal illuminance is a target
 * multiple of the sky's, the sky untouched.
 *
 * The target is either the paper's fixed 4:1 (the sun:sky ratio the paper
 * quotes for a CIE clear sky) or the IES clear-sky ratio for the sun's
 * elevation, E_dh / E_kh with E_dh = E_dn sin h, E_dn = E_xn exp(-c m),
 * E_kh = 0.8 + 15.5 sqrt(sin h) klx (IES RP-21 1984; module sky's
 * sunlit_daylight_compute), which runs from about 0.9 at 10 degrees to 6.3
 * at the zenith: the fixed 4 holds only near 35-40 degrees. The third
 * target follows the sky that was fitted (SUNLIT_RATIO_FITTED_SKY): a CIE
 * clear type takes the IES clear-sky ratio, a partly cloudy type the IES
 * partly cloudy one (c = 0.80, E_kh = 0.3 + 45 sin h klx), and an overcast
 * type has no direct sun to aim at.
 *
 * The premise of all three is an outdoor daylight panorama whose brightest
 * source is the sun: the correction asks sunlit_classify_scene first and
 * scales only a daylight map with a sun, or a twilight one with a disc above
 * the horizon, unless the caller forces it.
 */
#include "correct.h"

#include <math.h>
#include <string.h>

void sunlit_compensation_params_init(sunlit_compensation_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->ratio_mode = SUNLIT_RATIO_FIXED;
    params->fixed_ratio = 4.0; /* the paper, section 4 */
    params->sun_index = -1; /* the sun detection marked, else the brightest */
    params->day_of_year = 0;
    params->condition = SUNLIT_SKY_CLEAR;
    params->force = 0;
}

/* The fitted sky's own sun:sky ratio at elevation_deg: the IES ratio of
 * the sky condition its CIE type stands for (Gillette 1984's clear and
 * partly cloudy formulas; CIE S 011's types 11-15 are the clear skies,
 * 6-10 the partly cloudy ones, 1-5 the overcast ones, which have no direct
 * sun); 0 for an overcast type, no fitted type, or the sun at or below the
 * horizon. */
static sunlit_status sky_own_ratio(const sunlit_scene_class *scene, double elevation_deg,
                                   int day_of_year, double *ratio)
{
    *ratio = 0.0;
    if (scene->sky_cie_type < 6)
        return SUNLIT_OK;
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    sunlit_sky_condition condition =
        scene->sky_cie_type >= 11 ? SUNLIT_SKY_CLEAR : SUNLIT_SKY_PARTLY_CLOUDY;
    sunlit_status status =
        sunlit_daylight_compute(elevation_deg, day_of_year, condition, &daylight);
    if (status == SUNLIT_OK)
        *ratio = daylight.ratio;
    return status;
}

static sunlit_status check_params(const sunlit_compensation_params *p)
{
    if (p->ratio_mode != SUNLIT_RATIO_FIXED && p->ratio_mode != SUNLIT_RATIO_IES &&
        p->ratio_mode != SUNLIT_RATIO_FITTED_SKY)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_compensate: ratio_mode %d is none of FIXED (0), IES "
                            "(1) and FITTED_SKY (2)",
                            (int)p->ratio_mode);
    if (p->force != 0 && p->force != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_compensate: force %d is neither 0 nor 1", p->force);
    if (!isfinite(p->fixed_ratio) || p->fixed_ratio <= 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_compensate: fixed_ratio %g must be finite and > 0",
                            p->fixed_ratio);
    if (p->day_of_year < 0 || p->day_of_year > 366)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_compensate: day_of_year %d is outside 0..366",
                            p->day_of_year);
    if (p->condition != SUNLIT_SKY_CLEAR && p->condition != SUNLIT_SKY_PARTLY_CLOUDY)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_compensate: sky condition %d has no sun (use clear "
                            "or partly cloudy)",
                            (int)p->condition);
    return SUNLIT_OK;
}

sunlit_status sunlit_correct_compensate(const sunlit_image *map,
                                        const sunlit_extraction *extraction,
                                        const sunlit_compensation_params *params,
                                        sunlit_compensation *out)
{
    const char *f = "sunlit_correct_compensate";
    if (!map || !extraction)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_compensate: NULL map or extraction");
    sunlit_compensation_params p;
    sunlit_compensation_params_init(&p);
    sunlit_status status = SUNLIT_OK;
    if (params)
        status = SUNLIT__STRUCT_IN(sunlit_compensation_params, &p, params, f);
    if (status == SUNLIT_OK)
        status = SUNLIT__STRUCT_CHECK(sunlit_compensation, out, f);
    if (status == SUNLIT_OK)
        status = check_params(&p);
    if (status != SUNLIT_OK)
        return status;

    int sun_index = 0;
    status = sunlit__correct_sun_index(extraction, p.sun_index, "sunlit_correct_compensate",
                                       &sun_index);
    if (status != SUNLIT_OK)
        return status;

    sunlit_analysis analysis;
    sunlit_analysis_init(&analysis);
    status = sunlit_analyze(map, extraction, &analysis);
    if (status != SUNLIT_OK)
        return status;
    sunlit_source sun;
    sunlit_source_init(&sun);
    status = sunlit_extraction_source(extraction, sun_index, &sun);
    if (status != SUNLIT_OK)
        return status;
    sunlit_scene_class scene;
    int daylight_sun = sunlit__correct_premise_holds(map, extraction, &sun, &scene, &status);
    if (status != SUNLIT_OK)
        return status;

    sunlit_compensation r;
    sunlit_compensation_init(&r);
    r.sun_elevation_deg = sun.elevation_deg;
    r.fixed_ratio = p.fixed_ratio;
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    double elevation = sunlit__clamp(sun.elevation_deg, -90.0, 90.0);
    status = sunlit_daylight_compute(elevation, p.day_of_year, p.condition, &daylight);
    if (status != SUNLIT_OK)
        return status;
    r.ies_ratio = daylight.ratio;
    r.scene_kind = scene.kind;
    r.scene_confidence = scene.confidence;
    r.sky_cie_type = scene.sky_cie_type;
    status = sky_own_ratio(&scene, elevation, p.day_of_year, &r.sky_ratio);
    if (status != SUNLIT_OK)
        return status;
    int applies = daylight_sun || p.force;
    if (!daylight_sun)
        r.warnings |= SUNLIT_CORRECT_WARN_NOT_DAYLIGHT;
    /* 1 while a target exists: an overcast fitted sky has none. */
    int has_target = 1;
    if (p.ratio_mode == SUNLIT_RATIO_IES) {
        if (!(daylight.ratio > 0.0) && applies)
            return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                                "sunlit_correct_compensate: the sun is at %.3f deg elevation, "
                                "where the IES formulas give no direct light and no ratio; "
                                "use the fixed ratio",
                                sun.elevation_deg);
        r.target_ratio = daylight.ratio;
        has_target = daylight.ratio > 0.0;
    } else if (p.ratio_mode == SUNLIT_RATIO_FITTED_SKY) {
        /* A sky no type could be fitted to is taken as clear, the ratio of
         * the sun the map most likely lost. */
        r.target_ratio = scene.sky_cie_type == 0 ? daylight.ratio : r.sky_ratio;
        has_target = r.target_ratio > 0.0;
        if (!has_target)
            r.warnings |= SUNLIT_CORRECT_WARN_NO_SUN_TARGET;
    } else {
        r.target_ratio = p.fixed_ratio;
    }
    /* A chosen target far from what the fitted sky itself gives at this
     * elevation: the fixed 4 under a sunset, the clear ratio under clouds. */
    if (p.ratio_mode != SUNLIT_RATIO_FITTED_SKY && r.sky_ratio > 0.0 && r.target_ratio > 0.0 &&
        (r.target_ratio > SUNLIT_CORRECT_RATIO_FAR_FACTOR * r.sky_ratio ||
         r.target_ratio * SUNLIT_CORRECT_RATIO_FAR_FACTOR < r.sky_ratio))
        r.warnings |= SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY;

    r.sky_illuminance_h_lx = analysis.sky_illuminance_h;
    r.sources_illuminance_h_lx = analysis.sources_illuminance_h;
    if (!(r.sky_illuminance_h_lx > 0.0) || !isfinite(r.sky_illuminance_h_lx))
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "sunlit_correct_compensate: the residual sky gives %g lx on the "
                            "horizontal plane, so no sun:sky ratio can be set",
                            r.sky_illuminance_h_lx);
    if (!(r.sources_illuminance_h_lx > 0.0) || !isfinite(r.sources_illuminance_h_lx))
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "sunlit_correct_compensate: the sources give %g lx on the "
                            "horizontal plane (a source at the horizon?), so no scale brings "
                            "them to the target",
                            r.sources_illuminance_h_lx);
    r.ratio_before = r.sources_illuminance_h_lx / r.sky_illuminance_h_lx;

    /* Only ever up: a map whose sun already outshines the target keeps it,
     * since a photograph overestimates the sun only through a processing
     * error that no ratio can identify. */
    double scale = has_target ? r.target_ratio / r.ratio_before : 1.0;
    r.already_met = has_target && !(scale > 1.0);
    r.scale_asked = scale > 1.0 ? scale : 1.0;
    r.scale = applies ? r.scale_asked : 1.0;

    double nits = sunlit_image_nits_per_unit(map, NULL);
    double rescale = sunlit__correct_source_rescale(&sun, nits);
    r.sun_flux_measured_lx = sun.illuminance_normal_lx * rescale;
    r.sun_illuminance_h_measured_lx = sun.illuminance_h_lx * rescale;
    r.sun_flux_corrected_lx = r.scale * r.sun_flux_measured_lx;
    r.sun_illuminance_h_corrected_lx = r.scale * r.sun_illuminance_h_measured_lx;
    r.sources_illuminance_h_corrected_lx = r.scale * r.sources_illuminance_h_lx;

    r.sun_clipped = sun.clipped;
    r.sun_index = sun_index;
    if (sun.clipped)
        r.warnings |= SUNLIT_CORRECT_WARN_CLIPPED_SUN;
    /* E_xn of the date: IES 127.5 klx times the eccentricity factor
     * (sunlit_daylight_compute). With an assumed nits_per_unit the lux
     * are relative and the bound says nothing. */
    r.extraterrestrial_lx = daylight.e_extraterrestrial_lx;
    sunlit_nits_source nits_source = SUNLIT_NITS_DEFAULT;
    sunlit_image_nits_per_unit(map, &nits_source);
    if (nits_source == SUNLIT_NITS_DEFAULT) {
        r.warnings |= SUNLIT_CORRECT_WARN_UNCALIBRATED;
    } else {
        if (r.sun_flux_measured_lx > r.extraterrestrial_lx)
            r.warnings |= SUNLIT_CORRECT_WARN_SUN_ABOVE_EXTRATERRESTRIAL;
        if (r.sun_flux_corrected_lx > r.extraterrestrial_lx)
            r.warnings |= SUNLIT_CORRECT_WARN_CORRECTED_ABOVE_EXTRATERRESTRIAL;
    }
    /* How much of the sky is open: with walls or trees hiding it the
     * sky's illuminance is low, so the ratio says little. The
     * classification measured it with the sun where the candidate is. */
    r.open_sky_fraction = -1.0;
    if (scene.sun_index == sun_index) {
        r.open_sky_fraction = scene.open_sky_fraction;
    } else {
        status = sunlit__correct_open_sky(map, extraction, sun.elevation_deg, sun.azimuth_deg,
                                          &r.open_sky_fraction, NULL, NULL);
        if (status == SUNLIT_ERROR_OUT_OF_MEMORY)
            return status;
    }
    if (r.open_sky_fraction < SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION)
        r.warnings |= SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED;
    return SUNLIT__STRUCT_OUT(sunlit_compensation, out, &r, f);
}

void sunlit_compensation_init(sunlit_compensation *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
