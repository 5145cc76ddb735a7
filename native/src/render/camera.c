/*
 * camera.c — Blender's camera model: perspective and orthographic view
 * planes with Blender's sensor fit and shift, clipping planes, thin-lens
 * depth of field.
 *
 * The view plane follows BKE_camera_params_compute_viewplane (Blender,
 * source/blender/blenkernel/intern/camera.c) for square pixels:
 *   - the sensor size is sensor_height for SENSOR_FIT_VERTICAL, else
 *     sensor_width (BKE_camera_sensor_size);
 *   - the fit is resolved from the image: AUTO becomes HORIZONTAL when
 *     width >= height, else VERTICAL (BKE_camera_sensor_fit), and the
 *     fitted side of `viewfac` pixels spans the sensor: so under AUTO the
 *     sensor width spans the larger side, whatever its name says;
 *   - one pixel is sensor / focal_length / viewfac wide at unit distance
 *     (perspective) or ortho_scale / viewfac scene units (orthographic);
 *   - shift moves the plane by shift * viewfac pixels: in units of the
 *     fitted side (the larger side under AUTO).
 * The camera looks down its local -Z with +Y up and +X right, the
 * camera-to-world matrix is the object's matrix_world with its scale
 * cleared (as Cycles does with the camera object's matrix).
 *
 * Clipping: Blender's clip start and end are planes perpendicular to the
 * view axis (depths), so along a ray of direction d (camera space, unit)
 * they are at t = clip / |d_z| (Cycles' camera kernel does the same).
 *
 * Depth of field: the thin lens of Pharr, Jakob, Humphreys, "Physically
 * Based Rendering", 3rd ed., sec. 6.2.3: a point on the lens disc (radius
 * focal_length / (2 f-number), Blender's aperture_fstop, with the focal
 * length's millimetres taken as 1e-3 scene units: Blender's metres) and
 * the point the pinhole ray meets the plane of focus (at focus_distance
 * along the view axis) define the ray; the disc is sampled with Shirley
 * and Chiu's concentric map.
 */
#include "camera.h"

#include "../sampling/sampling.h"

#include <math.h>
#include <string.h>

/* Below this length a ray direction's squared components may have
 * underflowed (1e-150 squared is 1e-300, well above DBL_MIN = 2.2e-308), so
 * sunlit__camera_generate_ray rescales it before normalising. */
#define RAY_LENGTH_SAFE 1e-150

void sunlit_camera_params_init(sunlit_camera_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->type = SUNLIT_CAMERA_PERSPECTIVE;
    for (int i = 0; i < 4; ++i)
        params->camera_to_world[i * 4 + i] = 1.0;
    /* Blender's default camera: a 50 mm lens on a 36 x 24 mm sensor. */
    params->focal_length_mm = 50.0;
    params->sensor_width_mm = 36.0;
    params->sensor_height_mm = 24.0;
    params->sensor_fit = SUNLIT_SENSOR_FIT_AUTO;
    params->ortho_scale = 6.0;
    params->clip_start = 0.1;
    params->clip_end = 1000.0;
    params->aperture_fstop = 0.0;
    params->focus_distance = 10.0;
}

/* A camera matrix is rigid up to a scale per axis (Blender lets the camera
 * object be scaled; its rays ignore it): the columns, once normalised, must
 * be orthogonal to within this (a cosine), and right-handed. */
#define CAMERA_ORTHOGONALITY_TOLERANCE 1e-4

static int finite_positive(double x)
{
    return isfinite(x) && x > 0.0;
}

static sunlit_status prepare_rotation(sunlit__camera *camera, const double m[16],
                                      const char *function)
{
    for (int i = 0; i < 16; ++i)
        if (!isfinite(m[i]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: camera.camera_to_world[%d] is not finite", function, i);
    if (fabs(m[12]) > 1e-9 || fabs(m[13]) > 1e-9 || fabs(m[14]) > 1e-9 ||
        fabs(m[15] - 1.0) > 1e-9)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.camera_to_world's last row is (%g, %g, %g, %g), not "
                            "(0, 0, 0, 1): not an affine transform",
                            function, m[12], m[13], m[14], m[15]);
    for (int c = 0; c < 3; ++c) {
        double length = sqrt(m[c] * m[c] + m[4 + c] * m[4 + c] + m[8 + c] * m[8 + c]);
        if (!(length > 1e-12))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: camera.camera_to_world's column %d (the camera's %c axis) "
                                "has zero length",
                                function, c, "XYZ"[c]);
        for (int r = 0; r < 3; ++r)
            camera->rotation[r][c] = m[r * 4 + c] / length;
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) {
            double dot = 0.0;
            for (int r = 0; r < 3; ++r)
                dot += camera->rotation[r][a] * camera->rotation[r][b];
            if (fabs(dot) > CAMERA_ORTHOGONALITY_TOLERANCE)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: camera.camera_to_world's axes %c and %c are not "
                                    "orthogonal (cosine %g): a sheared camera",
                                    function, "XYZ"[a], "XYZ"[b], dot);
        }
    const double(*R)[3] = camera->rotation;
    double det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
                 R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
                 R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
    if (det < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.camera_to_world mirrors (negative determinant): the "
                            "image would be flipped",
                            function);
    for (int r = 0; r < 3; ++r)
        camera->position[r] = m[r * 4 + 3];
    return SUNLIT_OK;
}

/* Embree takes a ray only if every component of its origin and direction
 * is at most FLT_LARGE = 1.844e18 in magnitude (Embree 3, RayK::valid() in
 * kernels/common/ray.h, FLT_LARGE in common/math/constants.h; Debian's
 * build asserts it and aborts). Every camera ray stays within it when the
 * camera's position, its orthographic plane, its lens and its clip start
 * are within CAMERA_MAX_COORDINATE scene units, and a perspective view
 * plane at unit distance within CAMERA_MAX_PLANE: tan(89.99994 deg), so
 * that its direction, normalised in double, is finite and its z not 0. */
#define CAMERA_MAX_COORDINATE 1e18
#define CAMERA_MAX_PLANE 1e6

static sunlit_status check_ray_range(const sunlit__camera *camera, const sunlit_camera_params *p,
                                     const char *function)
{
    double reach = 0.0; /* the largest |coordinate| of the plane's corners */
    const double xs[2] = {camera->plane_left,
                          camera->plane_left + camera->width * camera->pixel_size};
    const double ys[2] = {camera->plane_top,
                          camera->plane_top - camera->height * camera->pixel_size};
    for (int k = 0; k < 2; ++k) {
        reach = fmax(reach, fabs(xs[k]));
        reach = fmax(reach, fabs(ys[k]));
        if (isnan(xs[k]) || isnan(ys[k]))
            reach = INFINITY;
    }
    if (p->type == SUNLIT_CAMERA_PERSPECTIVE && !(reach <= CAMERA_MAX_PLANE))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.focal_length_mm %g, sensor_width_mm / sensor_height_mm "
                            "and shift_x %g / shift_y %g give a view plane reaching %g at unit "
                            "distance (a field of view of 180 deg or more); at most %g",
                            function, p->focal_length_mm, p->shift_x, p->shift_y, reach,
                            CAMERA_MAX_PLANE);
    double position = fmax(fabs(camera->position[0]),
                           fmax(fabs(camera->position[1]), fabs(camera->position[2])));
    if (!(position <= CAMERA_MAX_COORDINATE))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.camera_to_world's translation reaches %g scene units; "
                            "rays start within %g",
                            function, position, CAMERA_MAX_COORDINATE);
    if (p->type == SUNLIT_CAMERA_ORTHOGRAPHIC && !(position + reach <= CAMERA_MAX_COORDINATE))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.ortho_scale %g and shift_x %g / shift_y %g put the view "
                            "plane %g scene units out; rays start within %g",
                            function, p->ortho_scale, p->shift_x, p->shift_y, position + reach,
                            CAMERA_MAX_COORDINATE);
    if (!(position + camera->lens_radius <= CAMERA_MAX_COORDINATE) ||
        (camera->lens_radius > 0.0 && !(camera->focus_distance <= CAMERA_MAX_COORDINATE)))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.focal_length_mm %g / aperture_fstop %g (a lens of radius "
                            "%g) or focus_distance %g reach past %g scene units",
                            function, p->focal_length_mm, p->aperture_fstop, camera->lens_radius,
                            camera->focus_distance, CAMERA_MAX_COORDINATE);
    if (!(p->clip_start <= CAMERA_MAX_COORDINATE))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.clip_start %g is past %g scene units", function,
                            p->clip_start, CAMERA_MAX_COORDINATE);
    return SUNLIT_OK;
}

sunlit_status sunlit__camera_prepare(sunlit__camera *camera, const sunlit_camera_params *p,
                                     int width, int height, const char *function)
{
    memset(camera, 0, sizeof *camera);
    if (p->type != SUNLIT_CAMERA_PERSPECTIVE && p->type != SUNLIT_CAMERA_ORTHOGRAPHIC)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.type %d is neither PERSPECTIVE (0) nor ORTHOGRAPHIC (1)",
                            function, (int)p->type);
    if (p->sensor_fit != SUNLIT_SENSOR_FIT_AUTO && p->sensor_fit != SUNLIT_SENSOR_FIT_HORIZONTAL &&
        p->sensor_fit != SUNLIT_SENSOR_FIT_VERTICAL)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.sensor_fit %d is not AUTO (0), HORIZONTAL (1) or "
                            "VERTICAL (2)",
                            function, (int)p->sensor_fit);
    sunlit_status status = prepare_rotation(camera, p->camera_to_world, function);
    if (status != SUNLIT_OK)
        return status;
    int dof = 0;
    if (!isfinite(p->aperture_fstop) || p->aperture_fstop < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.aperture_fstop %g must be 0 (a pinhole) or > 0", function,
                            p->aperture_fstop);
    dof = p->aperture_fstop > 0.0;
    if ((p->type == SUNLIT_CAMERA_PERSPECTIVE || dof) && !finite_positive(p->focal_length_mm))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.focal_length_mm %g must be finite and > 0", function,
                            p->focal_length_mm);
    if (p->type == SUNLIT_CAMERA_PERSPECTIVE) {
        if (p->sensor_fit == SUNLIT_SENSOR_FIT_VERTICAL) {
            if (!finite_positive(p->sensor_height_mm))
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: camera.sensor_height_mm %g must be finite and > 0 "
                                    "(SENSOR_FIT_VERTICAL)",
                                    function, p->sensor_height_mm);
        } else if (!finite_positive(p->sensor_width_mm)) {
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: camera.sensor_width_mm %g must be finite and > 0", function,
                                p->sensor_width_mm);
        }
    } else if (!finite_positive(p->ortho_scale)) {
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.ortho_scale %g must be finite and > 0 (ORTHOGRAPHIC)",
                            function, p->ortho_scale);
    }
    if (!isfinite(p->shift_x) || !isfinite(p->shift_y))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.shift_x %g / shift_y %g must be finite", function,
                            p->shift_x, p->shift_y);
    if (!isfinite(p->clip_start) || p->clip_start < 0.0 || isnan(p->clip_end) ||
        !(p->clip_end > p->clip_start))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.clip_start %g and clip_end %g must satisfy 0 <= start < "
                            "end (start finite)",
                            function, p->clip_start, p->clip_end);
    if (dof && !finite_positive(p->focus_distance))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: camera.focus_distance %g must be finite and > 0 with depth of "
                            "field (aperture_fstop %g)",
                            function, p->focus_distance, p->aperture_fstop);

    camera->type = p->type;
    camera->width = width;
    camera->height = height;
    /* BKE_camera_sensor_fit and BKE_camera_sensor_size (file comment). */
    int fit_horizontal = p->sensor_fit == SUNLIT_SENSOR_FIT_HORIZONTAL ||
                         (p->sensor_fit == SUNLIT_SENSOR_FIT_AUTO && width >= height);
    double viewfac = fit_horizontal ? (double)width : (double)height;
    double extent; /* the fitted side's extent on the view plane */
    if (p->type == SUNLIT_CAMERA_PERSPECTIVE) {
        double sensor = p->sensor_fit == SUNLIT_SENSOR_FIT_VERTICAL ? p->sensor_height_mm
                                                                     : p->sensor_width_mm;
        extent = sensor / p->focal_length_mm;
    } else {
        extent = p->ortho_scale;
    }
    camera->pixel_size = extent / viewfac;
    camera->plane_left = (-0.5 * width + p->shift_x * viewfac) * camera->pixel_size;
    camera->plane_top = (0.5 * height + p->shift_y * viewfac) * camera->pixel_size;
    camera->clip_start = p->clip_start;
    camera->clip_end = p->clip_end;
    camera->lens_radius = dof ? p->focal_length_mm * 1e-3 / (2.0 * p->aperture_fstop) : 0.0;
    camera->focus_distance = p->focus_distance;
    return check_ray_range(camera, p, function);
}

static void rotate(const sunlit__camera *camera, const double v[3], double out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = camera->rotation[r][0] * v[0] + camera->rotation[r][1] * v[1] +
                 camera->rotation[r][2] * v[2];
}

void sunlit__camera_generate_ray(const sunlit__camera *camera, double raster_x, double raster_y,
                                 double lens_u0, double lens_u1, float origin[3],
                                 float direction[3], float *t_min, float *t_max)
{
    double plane_x = camera->plane_left + raster_x * camera->pixel_size;
    double plane_y = camera->plane_top - raster_y * camera->pixel_size;
    double o[3], d[3];
    if (camera->type == SUNLIT_CAMERA_PERSPECTIVE) {
        o[0] = o[1] = o[2] = 0.0;
        d[0] = plane_x;
        d[1] = plane_y;
        d[2] = -1.0;
    } else {
        o[0] = plane_x;
        o[1] = plane_y;
        o[2] = 0.0;
        d[0] = d[1] = 0.0;
        d[2] = -1.0;
    }
    if (camera->lens_radius > 0.0) {
        /* The pinhole ray meets the plane of focus (depth focus_distance,
         * where d_z = -1) at o + focus_distance * d; the lens ray leaves a
         * point of the disc (around o: the orthographic camera's lens moves
         * with its plane point) towards it. */
        double disc[2];
        sunlit__warp_concentric_disc(lens_u0, lens_u1, disc);
        double focus[3] = {o[0] + camera->focus_distance * d[0],
                           o[1] + camera->focus_distance * d[1],
                           o[2] + camera->focus_distance * d[2]};
        o[0] += camera->lens_radius * disc[0];
        o[1] += camera->lens_radius * disc[1];
        for (int i = 0; i < 3; ++i)
            d[i] = focus[i] - o[i];
    }
    double length = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(length >= RAY_LENGTH_SAFE)) {
        /* A lens ray towards a plane of focus at a distance near DBL_MIN
         * has components of about 1e-308, whose squares underflow to 0:
         * d / |d| was 0 / 0, a NaN ray (found by fuzz_scene_update). d_z is
         * -focus_distance < 0, so the largest component is never 0; divided
         * by it first, |d| is at least 1. Ordinary rays (|d| >= 1) never
         * come here, so their directions stay bit for bit. */
        double largest = fmax(fabs(d[0]), fmax(fabs(d[1]), fabs(d[2])));
        for (int i = 0; i < 3; ++i)
            d[i] /= largest;
        length = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    }
    for (int i = 0; i < 3; ++i)
        d[i] /= length;
    /* Clip planes are depths along the view axis: t = depth / |d_z|. */
    double inverse_cos = 1.0 / fabs(d[2]);
    *t_min = (float)(camera->clip_start * inverse_cos);
    *t_max = (float)(camera->clip_end * inverse_cos);
    double world_o[3], world_d[3];
    rotate(camera, o, world_o);
    rotate(camera, d, world_d);
    for (int i = 0; i < 3; ++i) {
        origin[i] = (float)(world_o[i] + camera->position[i]);
        direction[i] = (float)world_d[i];
    }
}

int sunlit__camera_project(const sunlit__camera *camera, const double world[3],
                           double raster[2])
{
    double rel[3] = {world[0] - camera->position[0], world[1] - camera->position[1],
                     world[2] - camera->position[2]};
    double local[3];
    for (int c = 0; c < 3; ++c) /* the rotation's transpose is its inverse */
        local[c] = camera->rotation[0][c] * rel[0] + camera->rotation[1][c] * rel[1] +
                   camera->rotation[2][c] * rel[2];
    if (!(local[2] < 0.0))
        return 0;
    double plane_x = local[0], plane_y = local[1];
    if (camera->type == SUNLIT_CAMERA_PERSPECTIVE) {
        plane_x /= -local[2];
        plane_y /= -local[2];
    }
    raster[0] = (plane_x - camera->plane_left) / camera->pixel_size;
    raster[1] = (camera->plane_top - plane_y) / camera->pixel_size;
    return 1;
}
