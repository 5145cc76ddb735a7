/*
 * brdf.h — the internal side of the tabular BRDF (module brdf): the table
 * layout, the coordinate transform in radians, and the helpers the readers,
 * the generators, the sampler and the checks share.
 *
 * Coordinates (the paper's fig. 1; Integra's "specular" system as read by
 * libbsdf): local frame with the normal n = +z. For an incident direction
 * w_i = (sin s cos p, sin s sin p, cos s) (towards the light):
 *   sigma s      = angle between w_i and n, [0, pi/2];
 *   r            = (-w_i.x, -w_i.y, w_i.z), the mirror direction;
 *   t0           = (cos s cos p, cos s sin p, sin s), the unit vector at r in
 *                  the plane of incidence pointing towards the normal side;
 *   b            = (-sin p, cos p, 0) = r x t0, so that (t0, b, r) is a
 *                  right-handed frame (t0 x b = r);
 *   theta t      = angle between r and w_o, [0, pi];
 *   phi f        = rotation of w_o about r from t0 towards b, [0, 2 pi):
 *     w_o = cos t r + sin t (cos f t0 + sin f b).
 * Isotropy: nothing depends on p; at s = 0 we take p = 0. At t = 0 phi is
 * undefined and is returned as 0.
 */
#ifndef SUNLIT__BRDF_H
#define SUNLIT__BRDF_H

#include "../core/core.h"
#include "../sampling/sampling.h"

#include <stdatomic.h>

#include <stddef.h>

/* Axis index names for the internal arrays. */
enum { SUNLIT__AXIS_SIGMA = 0, SUNLIT__AXIS_THETA = 1, SUNLIT__AXIS_PHI = 2 };

/* The sampling tables of one sigma slice share the cell grid of the table. */
typedef struct sunlit__brdf_sampler {
    int theta_cells, phi_cells;
    double *theta_edges; /* theta_cells + 1, radians, 0 .. pi */
    double *phi_edges;   /* phi_cells + 1, radians, 0 .. 2 pi */
    double *cell_solid_angle; /* theta_cells * phi_cells, sr */
    sunlit__distribution_2d *slice; /* one per sigma node */
} sunlit__brdf_sampler;

struct sunlit_brdf {
    atomic_int references; /* sunlit_brdf_retain / _release; 1 at creation */
    int n[3];           /* sizes of the sigma, theta, phi axes */
    double *axis[3];    /* radians, strictly increasing */
    /* 1: phi axis covers [0, pi] and values for phi > pi are mirrored
     * (plane symmetry of an isotropic BRDF); 0: periodic over 2 pi. */
    int phi_mirrored;
    double *value;      /* pi * f_r, [sigma][theta][phi][rgb] */
    double *pole;       /* [sigma][rgb]: phi-average of the first theta row */
    int sampler_ready;
    sunlit__brdf_sampler sampler;
};

/* Index of value (i_sigma, i_theta, i_phi, channel 0). */
static inline size_t sunlit__brdf_index(const sunlit_brdf *b, int is, int it, int ip)
{
    return (((size_t)is * b->n[1] + (size_t)it) * b->n[2] + (size_t)ip) * 3;
}

/* Allocate a table with the given axes (radians), values zero. Validates the
 * axes (counts, ranges, strictly increasing) with messages naming `what`. */
sunlit_status sunlit__brdf_new(const int n[3], const double *const axes[3], const char *what,
                               sunlit_brdf **out);

/* Recompute the pole averages of sigma row is. */
void sunlit__brdf_update_pole(sunlit_brdf *b, int is);

/* Build the sampling tables (after the values are final). */
sunlit_status sunlit__brdf_build_sampler(sunlit_brdf *b);
void sunlit__brdf_release_sampler(sunlit_brdf *b);

/* Evaluation in table coordinates (radians), pi * f_r, without any horizon
 * test: the value the table holds at (sigma, theta, phi). */
void sunlit__brdf_lookup(const sunlit_brdf *b, double sigma, double theta, double phi,
                         double rgb[3]);

/* Value at sigma node is exactly (no interpolation in sigma). */
void sunlit__brdf_lookup_slice(const sunlit_brdf *b, int is, double theta, double phi,
                               double rgb[3]);

/* Coordinate transform (radians). directions: w_i, w_o need not be unit. */
void sunlit__brdf_to_angles(const double wi[3], const double wo[3], double *sigma,
                            double *theta, double *phi);
/* With incidence azimuth psi (radians); the public form uses psi = 0. */
void sunlit__brdf_from_angles(double sigma, double psi, double theta, double phi,
                              double wi[3], double wo[3]);
/* Directions at which a table node is filled by a generator or a
 * resampler: those of (sigma, theta, phi), except that a w_i or w_o closer
 * to the horizon than `lift` radians is raised to that elevation, in the
 * same azimuth. Nodes never looked at (below the horizon) then hold the
 * continuation of the BRDF, so trilinear interpolation in a cell cut by the
 * horizon is not dragged towards 0; and the grazing node sigma = 90 holds a
 * value representative of its last interval rather than the divergent
 * limit of microfacet lobes (1 / cos terms). */
void sunlit__brdf_node_directions(double sigma, double theta, double phi, double lift,
                                  double wi[3], double wo[3]);
/* The lift for a table: half its last sigma interval, within [1e-3, 0.05]
 * radians (the resolution study in docs/brdf.md chose it: a fixed lift is
 * too small for coarse tables and too large for fine ones). */
double sunlit__brdf_node_lift(const sunlit_brdf *b);

/* cos(theta_o) of the w_o given by (sigma, theta, phi): the height of w_o
 * above the surface, cos t cos s + sin t sin s cos f. */
static inline double sunlit__brdf_cos_out(double cos_s, double sin_s, double theta, double phi);

#include <math.h>
static inline double sunlit__brdf_cos_out(double cos_s, double sin_s, double theta, double phi)
{
    return cos(theta) * cos_s + sin(theta) * sin_s * cos(phi);
}

/* The one conversion from what a table holds, pi * f_r (the paper's
 * convention: L = (1/pi) Int BRDF cos I dw, so a white Lambertian surface
 * stores 1), to the f_r (1/sr) that a renderer multiplies by
 * L_i cos dw. Everything at the tracer's boundary goes through it. */
static inline double sunlit__brdf_table_to_fr(double pi_fr)
{
    return pi_fr * (1.0 / SUNLIT__PI);
}

/* The sampler and its pdf without validation (the tracer's fast path):
 * brdf prepared (sunlit__brdf_sampler_ready), wi unit with wi.z > 0. Draws
 * wo for a given wi, the table's own direction; backward tracing uses it
 * through reciprocity (material.c). */
void sunlit__brdf_sample_unchecked(const sunlit_brdf *brdf, const double wi[3], double u1,
                                   double u2, double wo[3], double *pdf_w);
double sunlit__brdf_pdf_unchecked(const sunlit_brdf *brdf, const double wi[3],
                                  const double wo[3]);
int sunlit__brdf_sampler_ready(const sunlit_brdf *brdf);

/* A function of the table coordinates (radians) giving pi f_r. */
typedef void (*sunlit__angles_function)(const void *context, double sigma, double theta,
                                        double phi, double rgb[3]);

/* Albedo of f at incidence sigma (radians) by the quadrature of analysis.c:
 * theta_rings rings about the mirror direction, phi_points per ring. */
void sunlit__albedo_quadrature(sunlit__angles_function f, const void *context, double sigma,
                               int theta_rings, int phi_points, double rgb[3]);

/* The CIE 1931 2-degree colour-matching functions at wavelength l (nm),
 * from Wyman, Sloan and Shirley's analytic fit (JCGT 2(2), 2013), within
 * about 1% of the tabulated functions. See spectral.c. */
void sunlit__cie1931_xyz(double l, double xyz[3]);

/* Spectral samples (wavelengths in nm, increasing) to linear Rec.709 RGB,
 * white-balanced so a flat spectrum of 1 gives (1, 1, 1). See spectral.c. */
void sunlit__spectrum_to_rgb(const double *wavelength_nm, const double *value, int count,
                             double rgb[3]);
/* The same conversion as a matrix: rgb_c = max(0, sum_k value_k w[3k + c]);
 * weights holds 3 * count doubles. */
void sunlit__spectrum_rgb_weights(const double *wavelength_nm, int count, double *weights);

#endif
