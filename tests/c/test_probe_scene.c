/*
 * test_probe_scene.c — the parts of `sunlit probe` that need no render
 * (native/cli/probe_scene.c, probe_picture.c), against geometry computed
 * here independently:
 *   - the sphere mesh is a closed, consistently oriented manifold (every
 *     directed edge once, its reverse once), every face points outwards,
 *     its vertices and normals are unit, its area and volume approach the
 *     unit sphere's from below within the inscribed polyhedron's bound;
 *   - the camera: the centre pixel's ray is the camera's -Z, the edge
 *     pixels' rays are the 54.4 deg field of view apart, the three spheres
 *     lie inside the picture, left to right, above the ground;
 *   - the grey sphere's levels on synthetic passes: the median split, the
 *     albedo and normal filters, the standard errors from the variance
 *     pass; under heavy multiplicative noise (400 pictures) the lit side's
 *     mean is the noise-free one within 4 standard errors and its reported
 *     error within 15% of its spread, where the brighter half by value
 *     reads 25% high;
 *   - the strip: panel k at columns [kW, (k+1)W), the IEC 61966-2-1
 *     encoding at known codes, the exposure to mid grey.
 */
#include "check.h"
#include "probe_picture.h"
#include "probe_scene.h"
#include "test_random.h"

#include <stdlib.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

static void sub(const float *a, const float *b, double out[3])
{
    for (int i = 0; i < 3; ++i)
        out[i] = (double)a[i] - (double)b[i];
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int compare_edges(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static void test_sphere_mesh(int segments, int rings)
{
    probe_mesh mesh;
    CHECK(probe_sphere_mesh(segments, rings, &mesh) == 0);
    CHECK(mesh.vertex_count == (int64_t)(rings - 1) * segments + 2);
    CHECK(mesh.triangle_count == 2 * (int64_t)segments * (rings - 1));
    for (int64_t v = 0; v < mesh.vertex_count; ++v) {
        const float *p = mesh.positions + 3 * v, *n = mesh.normals + 3 * v;
        CHECK_NEAR(p[0] * p[0] + p[1] * p[1] + p[2] * p[2], 1.0, 1e-6);
        CHECK(p[0] == n[0] && p[1] == n[1] && p[2] == n[2]);
    }
    /* Directed edges: a closed surface oriented consistently uses each
     * directed edge exactly once and each reversed edge exactly once. */
    int64_t edges = 3 * mesh.triangle_count;
    uint64_t *directed = malloc((size_t)edges * sizeof *directed);
    double area = 0.0, volume = 0.0, least_distance = 1.0;
    int outward = 1, in_range = 1;
    for (int64_t t = 0; t < mesh.triangle_count; ++t) {
        const uint32_t *i = mesh.indices + 3 * t;
        for (int k = 0; k < 3; ++k) {
            in_range = in_range && i[k] < (uint32_t)mesh.vertex_count;
            directed[3 * t + k] = ((uint64_t)i[k] << 32) | i[(k + 1) % 3];
        }
        if (!in_range)
            break;
        const float *a = mesh.positions + 3 * i[0], *b = mesh.positions + 3 * i[1],
                    *c = mesh.positions + 3 * i[2];
        double ab[3], ac[3], normal[3];
        sub(b, a, ab);
        sub(c, a, ac);
        cross(ab, ac, normal);
        double centroid[3];
        for (int k = 0; k < 3; ++k)
            centroid[k] = ((double)a[k] + b[k] + c[k]) / 3.0;
        outward = outward && dot(normal, centroid) > 0.0;
        double twice_area = sqrt(dot(normal, normal));
        area += 0.5 * twice_area;
        double pa0[3] = {a[0], a[1], a[2]};
        least_distance = fmin(least_distance, fabs(dot(normal, pa0)) / twice_area);
        /* The divergence theorem: V = sum over faces of (a . (b x c)) / 6. */
        double pa[3] = {a[0], a[1], a[2]}, pb[3] = {b[0], b[1], b[2]},
               pc[3] = {c[0], c[1], c[2]}, bc[3];
        cross(pb, pc, bc);
        volume += dot(pa, bc) / 6.0;
    }
    CHECK(in_range);
    CHECK(outward);
    qsort(directed, (size_t)edges, sizeof *directed, compare_edges);
    int unique = 1, closed = 1;
    for (int64_t e = 1; e < edges; ++e)
        unique = unique && directed[e] != directed[e - 1];
    for (int64_t e = 0; e < edges && closed; ++e) {
        uint64_t reverse = (directed[e] << 32) | (directed[e] >> 32);
        closed = bsearch(&reverse, directed, (size_t)edges, sizeof *directed,
                         compare_edges) != NULL;
    }
    CHECK(unique);
    CHECK(closed);
    free(directed);
    /* Inscribed in the unit sphere and convex, containing the ball of the
     * faces' least distance from the centre: the area and volume lie
     * between that ball's and the unit sphere's. */
    CHECK(area < 4.0 * pi && area > 4.0 * pi * least_distance * least_distance);
    CHECK(volume < 4.0 * pi / 3.0 &&
          volume > 4.0 * pi / 3.0 * least_distance * least_distance * least_distance);
    /* And close to them when fine: no face's corner is farther than the
     * coarser step from its centre, so no face is nearer than cos(step). */
    double step = fmax(2.0 * pi / segments, pi / rings);
    CHECK(least_distance > cos(step));
    probe_mesh_free(&mesh);
}

static void test_camera(void)
{
    const int width = 200, height = probe_height(200);
    CHECK(height == 100);
    CHECK(probe_height(1) == 1);
    sunlit_camera_params camera;
    probe_camera(width, height, &camera);
    CHECK(camera.size == sizeof camera);
    const double *m = camera.camera_to_world;
    double origin[3], d[3];
    probe_pixel_ray(width, height, 0.5 * width, 0.5 * height, origin, d);
    /* Blender's camera looks down its -Z: minus the matrix's third column. */
    CHECK_NEAR(d[0], -m[2], 1e-12);
    CHECK_NEAR(d[1], -m[6], 1e-12);
    CHECK_NEAR(d[2], -m[10], 1e-12);
    for (int i = 0; i < 3; ++i)
        CHECK_NEAR(origin[i], m[4 * i + 3], 0.0);
    /* The matrix is a rotation: orthonormal columns, determinant +1. */
    double x[3] = {m[0], m[4], m[8]}, y[3] = {m[1], m[5], m[9]}, z[3] = {m[2], m[6], m[10]},
           xy[3];
    CHECK_NEAR(dot(x, x), 1.0, 1e-12);
    CHECK_NEAR(dot(y, y), 1.0, 1e-12);
    CHECK_NEAR(dot(x, y), 0.0, 1e-12);
    cross(x, y, xy);
    CHECK_NEAR(dot(xy, z), 1.0, 1e-12);
    CHECK(y[2] > 0.0); /* +Y up in the picture is up in the world */
    /* The field of view across the width: 2 atan(36 / 2 / 35). */
    double left[3], right[3];
    probe_pixel_ray(width, height, 0.0, 0.5 * height, origin, left);
    probe_pixel_ray(width, height, width, 0.5 * height, origin, right);
    CHECK_NEAR(acos(dot(left, right)), 2.0 * atan(18.0 / 35.0), 1e-9);
    /* The spheres project inside the picture, left to right, on the ground
     * and below the horizon's row. */
    double previous_column = -1.0;
    for (int k = 0; k < PROBE_SPHERE_COUNT; ++k) {
        const probe_sphere *s = &probe_spheres[k];
        CHECK_NEAR(s->center[2], s->radius, 0.0); /* resting on z = 0 */
        double v[3] = {s->center[0] - m[3], s->center[1] - m[7], s->center[2] - m[11]};
        double depth = -dot(v, z);
        CHECK(depth > 3.0 * s->radius);
        double column = 0.5 * width + dot(v, x) / depth * 35.0 / 36.0 * width;
        double row = 0.5 * height - dot(v, y) / depth * 35.0 / 36.0 * width;
        double radius_px = s->radius / depth * 35.0 / 36.0 * width;
        CHECK(column - radius_px > 0.0 && column + radius_px < width);
        CHECK(row - radius_px > 0.0 && row + radius_px < height);
        CHECK(column > previous_column);
        previous_column = column;
        /* The pixel ray through that point passes through the centre. */
        probe_pixel_ray(width, height, column, row, origin, d);
        double w[3] = {s->center[0] - origin[0], s->center[1] - origin[1],
                       s->center[2] - origin[2]};
        double off_axis[3];
        cross(w, d, off_axis);
        CHECK_NEAR(sqrt(dot(off_axis, off_axis)), 0.0, 1e-9);
    }
}

/* The unit normal of the grey sphere where pixel (px, py)'s ray first
 * meets it; 0 when it misses the sphere of radius `radius`. */
static int grey_normal(int width, int height, int px, int py, double radius, double n[3])
{
    const probe_sphere *s = &probe_spheres[PROBE_GREY_SPHERE];
    double o[3], d[3];
    probe_pixel_ray(width, height, px + 0.5, py + 0.5, o, d);
    double oc[3] = {o[0] - s->center[0], o[1] - s->center[1], o[2] - s->center[2]};
    double b = dot(oc, d), disc = b * b - (dot(oc, oc) - radius * radius);
    if (disc <= 0.0)
        return 0;
    double full = b * b - (dot(oc, oc) - s->radius * s->radius);
    double t = -b - sqrt(full);
    for (int i = 0; i < 3; ++i)
        n[i] = (oc[i] + t * d[i]) / s->radius;
    return 1;
}

static void test_grey_sphere_levels(void)
{
    const int width = 160, height = probe_height(160);
    size_t pixels = (size_t)width * height;
    float *rgb = calloc(pixels * 4, sizeof(float));
    float *albedo = malloc(pixels * 3 * sizeof(float));
    float *normal = calloc(pixels * 3, sizeof(float));
    /* Every pixel's channels have a variance of the mean of 0.04: a
     * luminance standard error of 0.2 (the weights sum to 1). */
    float *variance = malloc(pixels * 3 * sizeof(float));
    for (size_t i = 0; i < 3 * pixels; ++i)
        variance[i] = 0.04f;
    int64_t inside = 0, upper = 0, lower = 0;
    for (int py = 0; py < height; ++py) {
        for (int px = 0; px < width; ++px) {
            size_t i = (size_t)py * width + px;
            for (int c = 0; c < 3; ++c)
                albedo[3 * i + c] = (float)PROBE_GREY_ALBEDO;
            normal[3 * i + 2] = 1.0f; /* the ground's */
            double n[3];
            if (!grey_normal(width, height, px, py, 0.9, n))
                continue;
            ++inside;
            for (int c = 0; c < 3; ++c)
                normal[3 * i + c] = (float)n[c];
            /* Lit from above: 3 on the upper half of the sphere, 1 below
             * (grey, so the luminance is the value). */
            float value = n[2] > 0.0 ? 3.0f : 1.0f;
            upper += n[2] > 0.0, lower += n[2] <= 0.0;
            for (int c = 0; c < 3; ++c)
                rgb[4 * i + c] = value;
        }
    }
    CHECK(inside > 500);
    probe_grey_levels levels;
    probe_grey_sphere_levels(width, height, rgb, 4, albedo, normal, variance, &levels);
    CHECK(levels.pixels_expected == inside);
    CHECK(levels.pixels == inside);
    CHECK_NEAR(levels.mean, (3.0 * upper + 1.0 * lower) / (double)inside, 1e-9);
    /* The brighter half: all 3 when more than half the pixels are lit. */
    if (upper >= inside - inside / 2)
        CHECK_NEAR(levels.lit_mean, 3.0, 1e-9);
    /* Independent pixels: 0.2 / sqrt(pixels averaged). */
    CHECK_NEAR(levels.mean_error, 0.2 / sqrt((double)inside), 1e-6);
    CHECK_NEAR(levels.lit_mean_error, 0.2 / sqrt((double)(inside - inside / 2)), 1e-6);
    /* Another albedo (the chrome's, the paint's) is not the grey card. */
    for (size_t i = 0; i < pixels; ++i)
        albedo[3 * i + 1] = 0.5f;
    probe_grey_sphere_levels(width, height, rgb, 4, albedo, normal, variance, &levels);
    CHECK(levels.pixels == 0 && levels.pixels_expected == inside && levels.mean == 0.0 &&
          levels.lit_mean == 0.0 && levels.mean_error == 0.0);
    /* One normal everywhere, the sphere's towards the camera: only the
     * pixels whose sphere normal is within acos(0.9) = 26 deg of it pass. */
    sunlit_camera_params camera;
    probe_camera(width, height, &camera);
    const probe_sphere *grey = &probe_spheres[PROBE_GREY_SPHERE];
    double view[3] = {camera.camera_to_world[3] - grey->center[0],
                      camera.camera_to_world[7] - grey->center[1],
                      camera.camera_to_world[11] - grey->center[2]};
    double length = sqrt(dot(view, view));
    int64_t near = 0;
    double near_sum = 0.0;
    for (int py = 0; py < height; ++py) {
        for (int px = 0; px < width; ++px) {
            size_t i = (size_t)py * width + px;
            albedo[3 * i + 1] = (float)PROBE_GREY_ALBEDO;
            for (int c = 0; c < 3; ++c)
                normal[3 * i + c] = (float)(view[c] / length);
            double n[3];
            if (grey_normal(width, height, px, py, 0.9, n) && dot(n, view) / length > 0.9) {
                ++near;
                near_sum += rgb[4 * i];
            }
        }
    }
    probe_grey_sphere_levels(width, height, rgb, 4, albedo, normal, variance, &levels);
    CHECK(near > 20 && near < inside / 2);
    CHECK(levels.pixels == near);
    CHECK_NEAR(levels.mean, near_sum / (double)near, 1e-9);
    free(variance);
    free(rgb);
    free(albedo);
    free(normal);
}

static void test_strip(void)
{
    CHECK_NEAR(probe_exposure(0.36), 0.5, 1e-15);
    CHECK(probe_exposure(0.0) == 1.0 && probe_exposure(-1.0) == 1.0);
    CHECK(probe_exposure(NAN) == 1.0 && probe_exposure(INFINITY) == 1.0);
    const int width = 4, height = 2, panels = 3;
    float panel[4 * 2 * 3];
    /* Linear values whose codes are known (IEC 61966-2-1: 0.18 -> 117.6,
     * 0.5 -> 187.5 (rounds to 188), 0.0031308 -> 10.3). */
    const float values[8] = {0.0f, 0.18f, 0.5f, 1.0f, 2.0f, -1.0f, 0.0031308f, NAN};
    const uint8_t codes[8] = {0, 118, 188, 255, 255, 0, 10, 0};
    uint8_t srgb[4 * 2 * 3 * 3];
    float linear[4 * 2 * 3 * 3];
    memset(srgb, 77, sizeof srgb);
    for (int k = 0; k < panels; ++k) {
        for (int i = 0; i < 8; ++i)
            for (int c = 0; c < 3; ++c)
                panel[3 * i + c] = (float)(values[i] * (k + 1));
        /* Exposure 1 / (k + 1) undoes the scale. */
        probe_picture_place(panel, 3, width, height, k, panels, 1.0 / (k + 1), linear, srgb);
    }
    int codes_right = 1, linear_right = 1;
    for (int k = 0; k < panels; ++k) {
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                int i = y * width + x;
                size_t at = 3 * ((size_t)y * width * panels + (size_t)k * width + x);
                for (int c = 0; c < 3; ++c) {
                    codes_right = codes_right && srgb[at + c] == codes[i];
                    float expected = values[i] * (k + 1);
                    linear_right = linear_right && (linear[at + c] == expected ||
                                                    (isnan(expected) && isnan(linear[at + c])));
                }
            }
        }
    }
    CHECK(codes_right);
    CHECK(linear_right);
}

static int compare_descending(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x < y) - (x > y);
}

/* The levels under noise: a sphere lit from above (luminance 0.5 + 2
 * max(n_z, 0)), each pixel multiplied by an independent exponential
 * factor of mean 1 (variance 1: heavy noise, skewed as a render's). Over
 * many such pictures the lit side's mean must be the noise-free one (the
 * side is chosen by geometry, not by the noisy values), and its reported
 * standard error the spread it really has; picking the brighter half by
 * value instead reads high, which shows the test can fail. */
static void test_grey_sphere_levels_under_noise(void)
{
    const int width = 96, height = probe_height(96), trials = 400;
    size_t pixels = (size_t)width * height;
    float *clean = calloc(pixels * 4, sizeof(float)), *rgb = calloc(pixels * 4, sizeof(float));
    float *albedo = malloc(pixels * 3 * sizeof(float)), *normal = calloc(pixels * 3, sizeof(float));
    float *variance = calloc(pixels * 3, sizeof(float));
    for (int py = 0; py < height; ++py)
        for (int px = 0; px < width; ++px) {
            size_t i = (size_t)py * width + px;
            double n[3];
            for (int c = 0; c < 3; ++c)
                albedo[3 * i + c] = (float)PROBE_GREY_ALBEDO;
            if (!grey_normal(width, height, px, py, 1.0, n))
                continue;
            float value = (float)(0.5 + 2.0 * (n[2] > 0.0 ? n[2] : 0.0));
            for (int c = 0; c < 3; ++c) {
                normal[3 * i + c] = (float)n[c];
                clean[4 * i + c] = value;
                variance[3 * i + c] = value * value; /* Exp(1) x value */
            }
        }
    probe_grey_levels truth;
    probe_grey_sphere_levels(width, height, clean, 4, albedo, normal, variance, &truth);
    CHECK(truth.pixels > 200);
    uint64_t state = 12345;
    double sum = 0.0, sum_sq = 0.0, by_value = 0.0, reported = 0.0;
    float *values = malloc(pixels * sizeof(float));
    for (int t = 0; t < trials; ++t) {
        for (size_t i = 0; i < pixels; ++i) {
            float factor = (float)-log(1.0 - test_next_uniform(&state));
            for (int c = 0; c < 3; ++c)
                rgb[4 * i + c] = clean[4 * i + c] * factor;
        }
        probe_grey_levels levels;
        probe_grey_sphere_levels(width, height, rgb, 4, albedo, normal, variance, &levels);
        sum += levels.lit_mean;
        sum_sq += levels.lit_mean * levels.lit_mean;
        reported += levels.lit_mean_error / trials;
        /* The brighter half by value, among the sphere's pixels (the same
         * count as the lit side: n - n / 2). */
        int64_t n = 0;
        for (size_t i = 0; i < pixels; ++i)
            if (clean[4 * i] > 0.0f)
                values[n++] = rgb[4 * i];
        qsort(values, (size_t)n, sizeof *values, compare_descending);
        double top = 0.0;
        for (int64_t i = 0; i < n - n / 2; ++i)
            top += values[i];
        by_value += top / (double)(n - n / 2) / trials;
    }
    double mean = sum / trials;
    double spread = sqrt(fmax(sum_sq / trials - mean * mean, 0.0));
    double standard_error = spread / sqrt((double)trials);
    printf("lit side under noise: %.5f against %.5f noise-free (standard error %.5f); "
           "reported error %.5f, measured spread %.5f; by value %.5f\n",
           mean, truth.lit_mean, standard_error, reported, spread, by_value);
    CHECK(fabs(mean - truth.lit_mean) < 4.0 * standard_error);
    CHECK(reported > 0.85 * spread && reported < 1.15 * spread);
    CHECK(by_value > truth.lit_mean + 10.0 * standard_error);
    free(values);
    free(clean);
    free(rgb);
    free(albedo);
    free(normal);
    free(variance);
}

int main(void)
{
    test_sphere_mesh(96, 48);
    test_sphere_mesh(3, 2);
    test_sphere_mesh(7, 5);
    probe_mesh mesh;
    CHECK(probe_sphere_mesh(2, 8, &mesh) == -1 && mesh.positions == NULL);
    CHECK(probe_sphere_mesh(8, 1, &mesh) == -1);
    test_camera();
    test_grey_sphere_levels();
    test_grey_sphere_levels_under_noise();
    test_strip();
    return check_report("test_probe_scene");
}
