/*
 * sunlit_brdf.h — tabular BRDFs (module brdf): isotropic RGB BRDF tables over
 * the paper's (sigma, theta, phi) coordinates, read from and written to
 * Integra's DDR files and MERL's binary files, evaluated, integrated and
 * importance-sampled, and analytic models baked into tables.
 *
 * Ownership: sunlit_brdf is reference counted (sunlit_core.h); a TABLE
 * material retains its table, so the caller may destroy its handle once the
 * material is made. A shared table is read-only.
 *
 * Units: angles in degrees; values are pi * f_r, the paper's convention (a
 * white Lambertian surface stores 1); directions are unit vectors of the
 * local frame, the normal +z, wi towards the light, wo towards the viewer.
 */
#ifndef SUNLIT_BRDF_H
#define SUNLIT_BRDF_H

#include "sunlit_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- tabular BRDFs (module brdf) ----------------------------------------- */

/* An isotropic RGB BRDF held as a table over the paper's coordinates
 * (fig. 1), the "specular" system of Integra's DDR files:
 *
 *   Local frame: the normal n = +z; directions point away from the surface
 *   (w_i towards the light, w_o towards the viewer). With
 *   w_i = (sin s, 0, cos s) (the table is isotropic, so the azimuth of w_i
 *   does not matter and is taken as 0):
 *     sigma s  angle between w_i and n, [0, 90] degrees;
 *     r        = (-sin s, 0, cos s), the mirror direction of w_i;
 *     theta t  angle between r and w_o, [0, 180] degrees;
 *     phi f    rotation of w_o about r, [0, 360) degrees, measured from the
 *              plane of incidence on the side of the normal (phi = 0 turns
 *              r towards n) towards +y:
 *              w_o = cos t r + sin t (cos f (cos s, 0, sin s) + sin f (0, 1, 0)).
 *   For another incidence azimuth everything turns with it about n.
 *   At theta = 0 phi is undefined: the table is evaluated there with the
 *   phi-average of its first theta row, so it is continuous across r.
 *
 * The table stores pi * f_r, as the paper does (a white Lambertian surface
 * stores 1; reflected radiance L_o = (1/pi) Int (pi f_r) L_i cos dw). Axes
 * need not be uniform (dense near theta = 0 for glossy lobes); evaluation is
 * trilinear in (sigma, theta, phi), clamped outside the sigma and theta
 * ranges. A phi axis that ends at or below 180 degrees declares plane
 * symmetry (phi and 360 - phi hold the same value, true of every isotropic
 * BRDF); a longer one is periodic over 360 degrees. Values are 0 when w_i or
 * w_o is below the surface (z <= 0). */
typedef struct sunlit_brdf sunlit_brdf;

typedef enum sunlit_brdf_axis {
    SUNLIT_BRDF_AXIS_SIGMA = 0,
    SUNLIT_BRDF_AXIS_THETA = 1,
    SUNLIT_BRDF_AXIS_PHI = 2
} sunlit_brdf_axis;

/* A new table with the given axes, in degrees, strictly increasing: sigma in
 * [0, 90] (n_sigma >= 1), theta in [0, 180] (n_theta >= 2), phi in [0, 360]
 * (n_phi >= 1; see above for the symmetric and periodic forms). Each axis
 * holds at most 4096 values and the table at most 2^26 nodes. Values start
 * at 0. The arrays are copied. */
SUNLIT_API sunlit_status sunlit_brdf_create(int n_sigma, const double *sigma_deg, int n_theta,
                                            const double *theta_deg, int n_phi,
                                            const double *phi_deg, sunlit_brdf **out);

/* Release the caller's reference (sunlit_brdf_release); NULL is a no-op. */
SUNLIT_API void sunlit_brdf_destroy(sunlit_brdf *brdf);

/* Reference counting, as for images: a table starts with its creator's
 * reference; retain adds one, release (= destroy) drops one and frees the
 * table at 0. A TABLE material retains its table (and a scene its
 * materials), so the caller may destroy its handle once the material is
 * made. Atomic counts: thread-safe on any table. A
 * shared table is read-only by contract: no set_value, set_values or
 * prepare while another holder has it. NULL is a no-op. */
SUNLIT_API void sunlit_brdf_retain(sunlit_brdf *brdf);
SUNLIT_API void sunlit_brdf_release(sunlit_brdf *brdf);

/* The number of references held (0 for NULL); for tests and diagnostics. */
SUNLIT_API int sunlit_brdf_reference_count(const sunlit_brdf *brdf);

/* The library's default axes for n_sigma x n_theta x n_phi nodes (each
 * >= 2): sigma over [0, 90] with node k at 90 sin(90 k / (n-1)) degrees
 * (dense near grazing incidence), theta quadratic over [0, 180] (node k
 * at 180 (k / (n-1))^2 degrees: dense near the mirror direction, where
 * glossy lobes live), phi uniform over [0, 180] (plane symmetry). The
 * caller's arrays must hold n_sigma, n_theta and n_phi doubles. */
SUNLIT_API sunlit_status sunlit_brdf_default_axes(int n_sigma, int n_theta, int n_phi,
                                                  double *sigma_deg, double *theta_deg,
                                                  double *phi_deg);

/* Number of nodes of an axis (0 for a NULL handle or an unknown axis). */
SUNLIT_API int sunlit_brdf_axis_size(const sunlit_brdf *brdf, sunlit_brdf_axis axis);
/* Copy an axis, degrees, into values[capacity]; *count receives its size.
 * values may be NULL for a size query. */
SUNLIT_API sunlit_status sunlit_brdf_axis_values(const sunlit_brdf *brdf, sunlit_brdf_axis axis,
                                                 double *values, int capacity, int *count);

/* Bytes of memory the table and its sampling tables take. */
SUNLIT_API size_t sunlit_brdf_memory_bytes(const sunlit_brdf *brdf);

/* The largest node value a table takes (pi * f_r, 1/sr times pi): 1e100.
 * Far beyond any surface (a mirror tabulated at 0.01 degree has pi f_r of
 * about 1e8), and small enough that the interpolation, the albedo
 * quadrature and the sampling tables' sums of up to 2^26 nodes stay finite
 * (DBL_MAX itself overflows the first sum, which made NaN). Larger values
 * are refused by set_value, set_values and the DDR and MERL readers. */
#define SUNLIT_BRDF_MAX_VALUE 1e100

/* Node values, pi * f_r per RGB channel (finite, 0..SUNLIT_BRDF_MAX_VALUE). set_value leaves the
 * sampling tables stale until sunlit_brdf_prepare(); set_values replaces
 * every node (n_sigma * n_theta * n_phi * 3 doubles, order
 * [sigma][theta][phi][rgb]) and prepares. Not thread-safe on the handle. */
SUNLIT_API sunlit_status sunlit_brdf_set_value(sunlit_brdf *brdf, int i_sigma, int i_theta,
                                               int i_phi, const double rgb[3]);
SUNLIT_API sunlit_status sunlit_brdf_get_value(const sunlit_brdf *brdf, int i_sigma,
                                               int i_theta, int i_phi, double rgb[3]);
SUNLIT_API sunlit_status sunlit_brdf_set_values(sunlit_brdf *brdf, const double *rgb,
                                                size_t count);

/* Build the importance-sampling tables from the current values (see
 * sunlit_brdf_sample). Loaders, bake and set_values call it. Cost: about
 * n_sigma * 64 * 64 * 9 evaluations. */
SUNLIT_API sunlit_status sunlit_brdf_prepare(sunlit_brdf *brdf);

/* pi * f_r (RGB) for unit directions w_i, w_o in the local frame (n = +z),
 * interpolated; 0 when either is below the surface. brdf must be a valid
 * handle. Thread-safe (const). */
SUNLIT_API void sunlit_brdf_evaluate(const sunlit_brdf *brdf, const double wi[3],
                                     const double wo[3], double rgb[3]);
/* The same in table coordinates, degrees (0 where w_o is below the surface). */
SUNLIT_API void sunlit_brdf_evaluate_angles(const sunlit_brdf *brdf, double sigma_deg,
                                            double theta_deg, double phi_deg, double rgb[3]);

/* The coordinate transform (degrees). to_angles: w_i, w_o non-zero (need
 * not be unit); sigma is clamped to [0, 90] for w_i below the surface;
 * phi in [0, 360), 0 at theta = 0. from_angles: unit w_i (azimuth 0) and
 * w_o. Pure, thread-safe. */
SUNLIT_API void sunlit_brdf_directions_to_angles(const double wi[3], const double wo[3],
                                                 double *sigma_deg, double *theta_deg,
                                                 double *phi_deg);
SUNLIT_API void sunlit_brdf_angles_to_directions(double sigma_deg, double theta_deg,
                                                 double phi_deg, double wi[3], double wo[3]);

/* Importance sampling of w_o for a given w_i (unit, local frame): (u1, u2)
 * uniform in [0, 1). The density is piecewise constant per unit solid angle
 * over the table's (theta, phi) cells (refined to at least 64 x 64), in
 * proportion to the luminance of pi f_r times cos(theta_o), built per sigma
 * node; between two sigma nodes one is chosen with its linear interpolation
 * weight and pdf_w is the same mixture, so sample and pdf agree exactly.
 * Output: w_o (unit; may lie below the surface, where value is 0), pdf_w
 * (per steradian) and value = pi f_r (RGB) at (w_i, w_o); the Monte Carlo
 * weight is value * cos(theta_o) / (pi * pdf_w). For w_i below the surface
 * *pdf_w = 0 and value = 0 (no sample). Fails with
 * SUNLIT_ERROR_INVALID_ARGUMENT if values changed since the last prepare.
 * Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_brdf_sample(const sunlit_brdf *brdf, const double wi[3],
                                            double u1, double u2, double wo[3], double *pdf_w,
                                            double rgb[3]);
/* The density sunlit_brdf_sample draws w_o with, per steradian. */
SUNLIT_API sunlit_status sunlit_brdf_pdf(const sunlit_brdf *brdf, const double wi[3],
                                         const double wo[3], double *pdf_w);

/* Directional-hemispherical reflectance (albedo) per channel for incidence
 * sigma_deg: (1/pi) Int (pi f_r) cos(theta_o) dw_o, by a quadrature over
 * (theta, phi) about the mirror direction with the horizon cut exactly
 * (about 256 x 128 evaluations). An energy-conserving table has albedo <= 1.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_albedo(const sunlit_brdf *brdf, double sigma_deg,
                                            double rgb[3]);

/* Relative RMS violation of Helmholtz reciprocity, f(w_i, w_o) vs
 * f(w_o, w_i), over a fixed set of direction pairs of the upper hemisphere
 * (luminance; 0 for an exactly reciprocal table):
 * sqrt(sum (a - b)^2 / sum ((a + b) / 2)^2). Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_reciprocity_error(const sunlit_brdf *brdf,
                                                       double *error);

/* Read an Integra DDR file (text; the specular coordinate system; values
 * pi * BRDF). Supported: TypeSym ASymmetrical (isotropic) and
 * PlaneSymmetrical, TypeColorModel RGB, BW and spectral (converted to
 * linear Rec.709 RGB through the CIE 1931 observer, white = flat spectrum),
 * TypeData Luminance Absolute and Intensity Absolute (kbdf factors
 * applied). Refused with SUNLIT_ERROR_UNSUPPORTED: anisotropic (psi with
 * more than one value, "ASymmetrical 4D"), AxiSymmetrical, DirSymmetrical,
 * Relative data, sigmaT offsets. Malformed input fails with
 * SUNLIT_ERROR_FORMAT and a message naming the file, the line and what was
 * expected. The table is prepared for sampling. */
SUNLIT_API sunlit_status sunlit_brdf_load_ddr(const char *path, sunlit_brdf **out);

/* Write a DDR file readable by sunlit_brdf_load_ddr and by libbsdf: RGB,
 * Luminance Absolute, PlaneSymmetrical or ASymmetrical after the phi axis,
 * values with 9 significant digits (a round trip within 5e-9 relative).
 * Atomic: written beside the destination and renamed over it. */
SUNLIT_API sunlit_status sunlit_brdf_save_ddr(const sunlit_brdf *brdf, const char *path);

/* Read a MERL BRDF database file (Matusik et al. 2003: three int32 sizes,
 * 90 x 90 x 180 by default, then 3 x n doubles R, G, B in the half/difference
 * parametrisation of Rusinkiewicz 1998 with the square-root theta_h index,
 * channel scales 1/1500, 1.15/1500, 1.66/1500) and resample it into a table
 * with sunlit_brdf_default_axes(n_sigma, n_theta, n_phi), interpolating the
 * MERL grid linearly. Negative samples (MERL's marker of unmeasured cells)
 * count as 0; NaN or Inf, a size that does not match the file, or sizes
 * outside [1, 1024] fail with SUNLIT_ERROR_FORMAT naming the file and
 * offset. */
SUNLIT_API sunlit_status sunlit_brdf_load_merl(const char *path, int n_sigma, int n_theta,
                                               int n_phi, sunlit_brdf **out);

/* Analytic models baked into tables (see docs/brdf.md for the formulas). */
typedef enum sunlit_brdf_model {
    /* pi f_r = albedo_rgb: Lambert 1760. */
    SUNLIT_BRDF_LAMBERT = 0,
    /* GGX microfacets (Walter et al. 2007, "Microfacet models for refraction
     * through rough surfaces", eq. 33) with Smith height-correlated masking
     * (Heitz 2014, "Understanding the masking-shadowing function", eq. 99)
     * and the exact Fresnel reflectance of a conductor of complex index
     * n + i k per channel (n = k = 0 gives a perfect reflector, F = 1). */
    SUNLIT_BRDF_GGX_CONDUCTOR = 1,
    /* The same with the Fresnel reflectance of a dielectric of index ior:
     * reflection only (an opaque coat). */
    SUNLIT_BRDF_GGX_DIELECTRIC = 2,
    /* A layered car paint after Ershov et al. 2001 ("Simulation of light
     * reflection from paint layers") and the AxF CPA2 model: a GGX clear
     * coat of index coat_ior over a base seen through it (Fresnel
     * transmission in and out, directions refracted) made of a Lambertian
     * colour and flakes, a GGX lobe of flake_roughness about the refracted
     * mirror direction; pearlescent flakes change colour from flake_rgb
     * (flake facing the light) to flake_rgb_far with the angle. */
    SUNLIT_BRDF_CAR_PAINT = 3
} sunlit_brdf_model;

typedef struct sunlit_brdf_model_params {
    size_t size; /* sizeof(sunlit_brdf_model_params), set by its _init */
    sunlit_brdf_model model;
    double albedo_rgb[3];  /* LAMBERT; CAR_PAINT: the base colour */
    double roughness;      /* GGX alpha (= perceptual roughness^2), > 0 */
    double ior_n[3];       /* GGX_CONDUCTOR: real part of the index per channel */
    double ior_k[3];       /* GGX_CONDUCTOR: imaginary part (extinction) */
    double ior;            /* GGX_DIELECTRIC: index of refraction (> 1) */
    double coat_ior;       /* CAR_PAINT: clear coat index */
    double coat_roughness; /* CAR_PAINT: clear coat GGX alpha */
    double flake_rgb[3];   /* CAR_PAINT: flake reflectance */
    double flake_rgb_far[3]; /* CAR_PAINT: pearlescent colour at 90 degrees */
    double flake_roughness;  /* CAR_PAINT: GGX alpha of the flake normals */
    double flake_weight;     /* CAR_PAINT: fraction of the base covered, [0, 1] */
    int pearlescent;         /* CAR_PAINT: 0 metallic, 1 pearlescent */
} sunlit_brdf_model_params;

/* Defaults: LAMBERT, albedo 0.8 grey; roughness 0.2; ior_n/k of gold at
 * R, G, B (0.18, 0.42, 1.37 / 3.42, 2.35, 1.77); ior 1.5; coat_ior 1.5,
 * coat_roughness 0.03; flake_rgb (0.9, 0.9, 0.9), flake_rgb_far
 * (0.2, 0.5, 0.9); flake_roughness 0.25; flake_weight 0.4; metallic; base
 * colour for CAR_PAINT from albedo_rgb. */
SUNLIT_API void sunlit_brdf_model_params_init(sunlit_brdf_model_params *params);

/* The model's pi f_r at unit directions (local frame), 0 below the surface.
 * Fails with SUNLIT_ERROR_INVALID_ARGUMENT on parameters out of range.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_model_evaluate(const sunlit_brdf_model_params *params,
                                                    const double wi[3], const double wo[3],
                                                    double rgb[3]);

/* The model's albedo per channel at incidence sigma_deg, by the same
 * quadrature as sunlit_brdf_albedo at a finer resolution (1024 x 256).
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_model_albedo(const sunlit_brdf_model_params *params,
                                                  double sigma_deg, double rgb[3]);

/* A table of the model on sunlit_brdf_default_axes(n_sigma, n_theta, n_phi),
 * prepared for sampling. n_sigma = n_theta = n_phi = 0 takes the model's
 * default (sunlit_brdf_bake_default_nodes, below). */
SUNLIT_API sunlit_status sunlit_brdf_bake(const sunlit_brdf_model_params *params, int n_sigma,
                                          int n_theta, int n_phi, sunlit_brdf **out);

/* The nodes per axis sunlit_brdf_bake uses for a model when given 0, 0, 0:
 * chosen per model so that the baked albedo stays within 1% of the
 * analytic model at sigma = 0..80 degrees with the default parameters
 * (docs/brdf.md, "Resolution study"). Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_bake_default_nodes(sunlit_brdf_model model, int *n_sigma,
                                                        int *n_theta, int *n_phi);

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_BRDF_H */
