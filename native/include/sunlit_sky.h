/*
 * sunlit_sky.h — the CIE standard general sky and IES daylight (module sky):
 * the relative luminance distributions of CIE S 011/E:2003, the
 * illuminances of the IES daylight model for a sun elevation, and rendering
 * either into an equirectangular map.
 *
 * Ownership: rendered maps are new sunlit_image handles the caller
 * destroys; everything else is plain data in the caller's structs.
 *
 * Units: elevations and azimuths in degrees, illuminance in lux, luminance
 * in cd/m^2.
 */
#ifndef SUNLIT_SKY_H
#define SUNLIT_SKY_H

#include "sunlit_image.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- CIE general sky and IES daylight (module sky) ------------------------ */

/* The CIE standard general sky (CIE S 011/E:2003 = ISO 15469:2004; Darula &
 * Kittler 2002): 15 relative luminance distributions, numbered 1..15, each a
 * gradation function phi(Z) = 1 + a exp(b / cos Z) times an indicatrix
 * f(chi) = 1 + c (exp(d chi) - exp(d pi/2)) + e cos^2 chi, normalised to the
 * zenith: L(dir) / L_z = f(chi) phi(Z) / (f(Z_s) phi(0)). Z is the zenith
 * angle of the direction, Z_s that of the sun, chi the angle between them. */
#define SUNLIT_CIE_SKY_TYPE_COUNT 15

/* The number of CIE sky types, 15. Thread-safe, pure. */
SUNLIT_API int sunlit_cie_sky_type_count(void);

/* The standard's (a, b, c, d, e) of `type` (1..15) into abcde[5], and its
 * English description (static storage) into *description; either output may
 * be NULL. SUNLIT_ERROR_INVALID_ARGUMENT for a type outside 1..15.
 * Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_sky_parameters(int type, double abcde[5],
                                                   const char **description);

/* L / L_z, the luminance of the CIE sky `type` in world direction
 * `direction` (Z up; need not be unit length, must not be zero) relative to
 * the zenith luminance, for a sun at sun_elevation_deg above the horizon
 * (-90..90; a sun below the horizon is allowed, the formulas stay finite)
 * and sun_azimuth_deg (from north, +Y, towards east, +X). Dimensionless;
 * exactly 1 at the zenith. The model covers the upper hemisphere only:
 * directions at or below the horizon give phi = 1 at the horizon itself
 * (the limit of exp(b / cos Z) for b < 0) and 0 strictly below it.
 * Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_relative_luminance(int type, double sun_elevation_deg,
                                                       double sun_azimuth_deg,
                                                       const double direction[3],
                                                       double *relative);

/* The horizontal illuminance of the relative sky, in steradians:
 * I = integral over the upper hemisphere of (L / L_z) cos(theta) d(omega),
 * so that a sky of zenith luminance L_z cd/m^2 gives E = L_z * I lux.
 * Independent of the sun's azimuth. Computed by nested adaptive
 * Gauss-Kronrod quadrature to a relative accuracy of about 1e-11, in a few
 * milliseconds. Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_horizontal_integral(int type, double sun_elevation_deg,
                                                        double *integral_sr);

/* The zenith luminance (cd/m^2) that makes the CIE sky `type` give the
 * horizontal sky illuminance e_sky_horizontal_lx (lux, >= 0):
 * L_z = E / sunlit_cie_horizontal_integral(). Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_zenith_luminance(int type, double sun_elevation_deg,
                                                     double e_sky_horizontal_lx,
                                                     double *zenith_nits);

/* The sky conditions of the IES daylight availability formulas (IES RP-21
 * 1984, Gillette; IESNA Lighting Handbook). Values are pinned. */
typedef enum sunlit_sky_condition {
    SUNLIT_SKY_CLEAR = 0,
    SUNLIT_SKY_PARTLY_CLOUDY = 1,
    SUNLIT_SKY_OVERCAST = 2 /* the sun is not seen: no direct component */
} sunlit_sky_condition;

/* "clear", "partly_cloudy", "overcast"; NULL for an unknown value. Static
 * storage, thread-safe. */
SUNLIT_API const char *sunlit_sky_condition_name(sunlit_sky_condition condition);

/* Absolute daylight levels from the IES formulas (docs/sky.md has every
 * formula and its source). Illuminances in lux. */
typedef struct sunlit_daylight {
    size_t size; /* sizeof(sunlit_daylight), set by its _init */
    double sun_elevation_deg;       /* as given */
    int day_of_year;                /* as given; 0 = mean Earth-Sun distance */
    sunlit_sky_condition condition; /* as given */
    double eccentricity_factor;     /* (r0/r)^2, 1 + 0.034 cos(2 pi (J - 2) / 365) */
    double e_extraterrestrial_lx;   /* 127.5 klx * eccentricity_factor */
    double air_mass;                /* Kasten & Young 1989, zenith clamped to 90 deg */
    double e_direct_normal_lx;      /* E_xn exp(-c m); 0 with the sun below the horizon */
    double e_direct_horizontal_lx;  /* e_direct_normal_lx * sin(h) */
    double e_sky_horizontal_lx;     /* A + B sin(h)^C; 0 with the sun below the horizon */
    double e_global_horizontal_lx;  /* direct + sky on the horizontal plane */
    double ratio;                   /* direct_h / sky_h; 0 when the sky is 0 */
} sunlit_daylight;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_daylight_init(sunlit_daylight *value);

/* Kasten & Young (1989) relative optical air mass for a zenith angle in
 * degrees: m = 1 / (cos z + 0.50572 (96.07995 - z)^-1.6364). 1.0 at z = 0,
 * about 37.9 at z = 90; zenith angles below 0 are taken as 0 and above 90 as
 * 90 (the formula has a pole at 96.08 deg, and below the horizon the sun's
 * path is not through the air column it models). Thread-safe, pure. */
SUNLIT_API double sunlit_air_mass(double zenith_deg);

/* The Earth-Sun distance correction (r0/r)^2 for day of year J (1..366):
 * 1 + 0.034 cos(2 pi (J - 2) / 365) (the IES handbook's form); J = 0 gives
 * exactly 1 (mean distance). Other values are clamped to 0..366.
 * Thread-safe, pure. */
SUNLIT_API double sunlit_eccentricity_factor(int day_of_year);

/* Daylight levels for a sun at sun_elevation_deg (-90..90) on day_of_year
 * (0 = mean distance, else 1..366) under `condition`. Below the horizon
 * (h < 0) the IES formulas do not apply and every illuminance is 0 (twilight
 * is outside the model). Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_daylight_compute(double sun_elevation_deg, int day_of_year,
                                                 sunlit_sky_condition condition,
                                                 sunlit_daylight *out);

/* A physically scaled equirectangular sky in cd/m^2. */
typedef struct sunlit_sky_render_params {
    size_t size; /* sizeof(sunlit_sky_render_params), set by its _init */
    int width;                     /* pixels, even, 8..65536; height = width / 2 */
    int cie_type;                  /* 1..15 */
    double sun_elevation_deg;      /* -90..90 */
    double sun_azimuth_deg;        /* from north (+Y) towards east (+X), world */
    int day_of_year;               /* 0 = mean distance, else 1..366 */
    sunlit_sky_condition condition;/* sets the absolute levels (IES) */
    int include_sun;               /* 1: draw the disc carrying E_dn */
    double sun_angular_radius_deg; /* (0, 5]; the real sun's 0.2665 */
    /* The Z rotation (degrees, right-handed about +Z) the panorama will be
     * shown with, as in Blender's Mapping node of type Point, which rotates
     * the lookup vector: image direction = Rz(rotation) * world direction.
     * The sky is drawn at image azimuth = world azimuth - hdri_rotation_deg,
     * so once shown that way the sun sits at sun_azimuth_deg in the world. */
    double hdri_rotation_deg;
    /* Ground luminance = ground_albedo * E_global_h / pi: a Lambertian ground
     * lit by the model's sun and sky (an assumption, not part of the CIE
     * standard), 0..1. */
    double ground_albedo;
    /* Sky samples per pixel are supersampling^2 (stratified, equal solid
     * angle), 1..16; pixels within a few degrees of the sun take 4x as
     * many per axis. */
    int supersampling;
    int threads;                   /* 0 = one per online processor, else 1..64 */
} sunlit_sky_render_params;

/* Defaults: width 1024, cie_type 12 (CIE standard clear sky), sun 45 deg
 * elevation at azimuth 180, day_of_year 0, SUNLIT_SKY_CLEAR, include_sun 1,
 * sun_angular_radius_deg 0.2665, hdri_rotation_deg 0, ground_albedo 0.2,
 * supersampling 4 (bench/bench_sky.c measures the choice), threads 0. */
SUNLIT_API void sunlit_sky_render_params_init(sunlit_sky_render_params *params);

/* What a render used and what its map holds. */
typedef struct sunlit_sky_render_info {
    size_t size; /* sizeof(sunlit_sky_render_info), set by its _init */
    double zenith_luminance_nits;  /* L_z of the CIE distribution */
    double ground_luminance_nits;  /* the lower hemisphere's constant */
    double sun_luminance_nits;     /* E_dn / (solid angle of the disc), 0 without sun */
    double sun_solid_angle_sr;     /* 2 pi (1 - cos r) */
    /* The disc's solid angle as rasterised (sum of pixel coverage times
     * pixel solid angle) before the luminance is renormalised to E_dn: how
     * well the coverage sub-grid resolved the disc. */
    double sun_drawn_solid_angle_sr;
    double sun_direction_image[3]; /* unit, in the panorama's own frame */
    int64_t sun_pixels;            /* pixels the disc touches */
    /* Measured on the written floats: sum over the disc's pixels of the
     * sun's share of L times the pixel's solid angle (lux; the irradiance at
     * normal incidence, cosines inside the disc being 1 to 1.1e-5). */
    double map_sun_irradiance_lx;
} sunlit_sky_render_info;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sky_render_info_init(sunlit_sky_render_info *value);

/* Render the sky of params (NULL = defaults) into a new width x width/2 map
 * *out (caller destroys) in cd/m^2: nits_per_unit is 1 and marked as known
 * (SUNLIT_NITS_CALLER), so sunlit_image_write_exr records whiteLuminance 1.
 * Pixels are grey (R = G = B = L): the CIE standard defines luminance only.
 * Sky pixels are the solid-angle mean of L_z * L/L_z over the pixel; the sun
 * disc (uniform, radius sun_angular_radius_deg) is added on top, its pixel
 * coverage computed on thin elevation strips (exact in azimuth) and its
 * luminance renormalised so the map carries
 * exactly E_dn at normal incidence (the whole disc is drawn, also a part
 * that dips below the horizon). info may be NULL; daylight (may be NULL)
 * receives the IES levels the map was scaled to (sunlit_daylight_compute of
 * the params' sun elevation, day and condition). Both, when given, must
 * have their size set by their _init. Runs on the library's default pool
 * (params->threads 0) or on a pool of params->threads threads made for the
 * call; thread-safe (no shared state). */
SUNLIT_API sunlit_status sunlit_sky_render(const sunlit_sky_render_params *params,
                                           sunlit_image **out,
                                           sunlit_sky_render_info *info,
                                           sunlit_daylight *daylight);

/* The same render on the device's threads: params->threads must be 0 (the
 * device decides). The map is bit for bit that of sunlit_sky_render, for
 * any thread count (each pixel is computed alone, rows are handed out in
 * chunks of 4). A failure is recorded on the device as well as on this
 * thread. Thread-safe; concurrent renders on one device take turns on its
 * pool. */
SUNLIT_API sunlit_status sunlit_sky_render_on(sunlit_device *device,
                                              const sunlit_sky_render_params *params,
                                              sunlit_image **out,
                                              sunlit_sky_render_info *info,
                                              sunlit_daylight *daylight);

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_SKY_H */
