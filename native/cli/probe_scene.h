/*
 * probe_scene.h — the scene `sunlit probe` renders a panorama on, as
 * artists judge an HDRI: a grey Lambertian sphere (albedo 0.18, the
 * photographer's grey card), a chrome sphere and a car-paint sphere on a
 * large grey ground plane, framed by one camera. Built through the public
 * API only.
 */
#ifndef SUNLIT_CLI_PROBE_SCENE_H
#define SUNLIT_CLI_PROBE_SCENE_H

#include "sunlit.h"

/* The grey card's reflectance: the 18% grey of photographic metering
 * (Kodak R-27 grey card; ISO 2720 puts mid-grey reflectance near 0.18).
 * The ground has the same. */
#define PROBE_GREY_ALBEDO 0.18

/* The spheres, left to right as the camera sees them. */
enum { PROBE_GREY_SPHERE = 0, PROBE_CHROME_SPHERE = 1, PROBE_PAINT_SPHERE = 2,
       PROBE_SPHERE_COUNT = 3 };

typedef struct probe_sphere {
    const char *name;
    double center[3]; /* world, metres (Z up) */
    double radius;
} probe_sphere;

extern const probe_sphere probe_spheres[PROBE_SPHERE_COUNT];

/* A UV sphere mesh of `segments` around and `rings` from pole to pole,
 * unit radius at the origin, with smooth per-vertex normals (the unit
 * position itself): (rings - 1) * segments + 2 vertices and
 * 2 * segments * (rings - 1) triangles, counter-clockwise seen from
 * outside. The arrays are malloc'ed (the caller frees them); 0, or -1
 * when segments < 3, rings < 2 or memory runs out. */
typedef struct probe_mesh {
    float *positions, *normals; /* vertex_count x 3 */
    uint32_t *indices;          /* triangle_count x 3 */
    int64_t vertex_count, triangle_count;
} probe_mesh;

int probe_sphere_mesh(int segments, int rings, probe_mesh *mesh);
void probe_mesh_free(probe_mesh *mesh);

/* The picture's height for a width: 2:1, the three spheres side by side. */
int probe_height(int width);

/* The camera framing the three spheres for a width x height picture. */
void probe_camera(int width, int height, sunlit_camera_params *camera);

/* The world ray of pixel (px + 0.5, py + 0.5) (row 0 at the top) through
 * the camera of probe_camera: the pinhole model of sunlit.h's camera
 * (looking down -Z, +Y up, the sensor width across the larger side). */
void probe_pixel_ray(int width, int height, double px, double py, double origin[3],
                     double direction[3]);

/* The meshes (three spheres, the ground) and their materials (grey
 * Lambert, chrome conductor, car paint baked into a table at its default
 * nodes, grey ground) into `scene`, which is not committed. 0, or the
 * library's status (its message in sunlit_last_error). *paint_nodes
 * (may be NULL) receives the car paint table's node counts. */
sunlit_status probe_scene_build(sunlit_scene *scene, int paint_nodes[3]);

/* The grey sphere's levels, probe_grey_sphere_levels's result. */
typedef struct probe_grey_levels {
    double mean, lit_mean; /* luminance, the map's units */
    /* Their standard errors, from the variance pass: sqrt(sum of the
     * pixels' variances of the mean) / pixels, the pixels' errors being
     * independent (each pixel its own random numbers). The variance pass
     * is the samples' variance / n, so with the Sobol sampler they are
     * conservative (docs/rendering.md, "Sampler"). */
    double mean_error, lit_mean_error;
    int64_t pixels, pixels_expected;
} probe_grey_levels;

/* The grey sphere as the render sees it, for the exposure: among the
 * pixels whose centre's ray meets the grey sphere shrunk by 10% (against
 * edge pixels that mix it with what is behind; pixels_expected counts
 * them), those where the render agrees (the albedo pass is the grey
 * card's and the normal pass within 26 deg of the sphere's normal there);
 * of these, the mean luminance of all (mean) and of "the lit side"
 * (lit_mean): the half of them whose sphere normal has the largest dot
 * product with the slope of the least-squares fit luminance = a + b . n
 * (the side the light comes from), chosen by geometry so that the
 * pixels' noise does not pick them. rgb: width x height x `channels`
 * floats; albedo, normal and variance (the passes): x 3. pixels is the
 * count (0: the sphere is not in the picture; the means are then 0). */
void probe_grey_sphere_levels(int width, int height, const float *rgb, int channels,
                              const float *albedo, const float *normal, const float *variance,
                              probe_grey_levels *levels);

#endif
