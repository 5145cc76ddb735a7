/*
 * camera.h — camera rays in Blender's convention (internal): a prepared
 * camera from sunlit_camera_params and the image size, rays through
 * raster positions, and the inverse (a world point to its raster
 * position) for the tests and for anyone who has to match Blender's
 * framing.
 *
 * Raster coordinates: x from the image's left edge, y from its TOP edge,
 * in pixels of the full image; pixel (i, j) covers [i, i+1) x [j, j+1) and
 * its centre is (i + 0.5, j + 0.5).
 */
#ifndef SUNLIT_RENDER_CAMERA_H
#define SUNLIT_RENDER_CAMERA_H

#include "../core/core.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sunlit__camera {
    sunlit_camera_type type;
    /* Camera to world with the scale cleared: columns of the rotation are
     * the camera's +X, +Y, +Z in the world; position its origin. */
    double rotation[3][3]; /* rotation[row][column] */
    double position[3];
    int width, height;     /* the full image, pixels */
    /* The view plane: camera-space x and y of raster (0, 0) (the top-left
     * corner) and the size of a pixel on it. PERSPECTIVE: on the plane at
     * distance 1 in front of the camera (z = -1); ORTHOGRAPHIC: in scene
     * units on the plane z = 0. */
    double plane_left, plane_top;
    double pixel_size;
    double clip_start, clip_end; /* along the view axis, scene units */
    double lens_radius;          /* scene units; 0 = pinhole */
    double focus_distance;       /* along the view axis, scene units */
} sunlit__camera;

/* Validate `params` (a message naming the field, prefixed by `function`)
 * and prepare the camera for a width x height image. */
sunlit_status sunlit__camera_prepare(sunlit__camera *camera, const sunlit_camera_params *params,
                                     int width, int height, const char *function);

/* The ray through raster position (raster_x, raster_y), the lens sampled
 * at (lens_u0, lens_u1) in [0, 1)^2 (unused by a pinhole): world origin,
 * unit world direction, and the clip range as distances t along it. */
void sunlit__camera_generate_ray(const sunlit__camera *camera, double raster_x, double raster_y,
                                 double lens_u0, double lens_u1, float origin[3],
                                 float direction[3], float *t_min, float *t_max);

/* The raster position a world point is seen at through the lens centre
 * (the pinhole or the lens's chief ray): 1 and raster[2], or 0 when the
 * point is not in front of the camera (on or behind its plane). The point
 * may project outside the image. */
int sunlit__camera_project(const sunlit__camera *camera, const double world[3],
                           double raster[2]);

#ifdef __cplusplus
}
#endif

#endif
