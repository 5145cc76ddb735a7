/*
 * probe_scene.c — see probe_scene.h. Metres, world Z up (Blender's frame):
 * the spheres rest on the ground z = 0 in a row along X, the camera looks
 * at them from the south (-Y), a little above their centres.
 */
#include "probe_scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const probe_sphere probe_spheres[PROBE_SPHERE_COUNT] = {
    {"grey", {-2.3, 0.0, 1.0}, 1.0},
    {"chrome", {0.0, 0.0, 1.0}, 1.0},
    {"car paint", {2.3, 0.0, 1.0}, 1.0},
};

/* The ground: a square of this half-size about the origin, large enough
 * that its edge sits within half a degree of the horizon seen from the
 * camera (2 m up, 500 m away: 0.23 deg), so it hides the lower hemisphere
 * of the panorama as a real ground would. */
static const double ground_half_size_m = 500.0;

/* The camera: 35 mm on a 36 mm wide sensor (a horizontal field of view of
 * 2 atan(18/35) = 54.4 deg), 7.5 m south of the middle sphere and 1.9 m up,
 * aimed at a point 0.85 m above the ground between them: the row of
 * spheres (6.6 m) fills about 85% of the width, the horizon near the top. */
static const double camera_eye[3] = {0.0, -7.5, 1.9};
static const double camera_target[3] = {0.0, 0.0, 0.85};
static const double camera_focal_mm = 35.0;
static const double camera_sensor_mm = 36.0;

/* Sphere tessellation: 96 x 48 keeps the silhouette within
 * 1 - cos(pi / 96) = 5e-4 of the radius (under a pixel at 2000 px wide);
 * the smooth normals hide the facets inside it. */
static const int sphere_segments = 96, sphere_rings = 48;

int probe_height(int width)
{
    int height = width / 2;
    return height < 1 ? 1 : height;
}

static void normalize(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; ++i)
        v[i] /= n;
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* The camera's axes in the world: right (+X), up (+Y) and back (+Z: the
 * camera looks down its -Z), from a look-at with the world's Z up. */
static void camera_axes(double right[3], double up[3], double back[3])
{
    double forward[3], world_up[3] = {0.0, 0.0, 1.0};
    for (int i = 0; i < 3; ++i)
        forward[i] = camera_target[i] - camera_eye[i];
    normalize(forward);
    cross(forward, world_up, right);
    normalize(right);
    cross(right, forward, up);
    for (int i = 0; i < 3; ++i)
        back[i] = -forward[i];
}

void probe_camera(int width, int height, sunlit_camera_params *camera)
{
    (void)width;
    (void)height;
    sunlit_camera_params_init(camera);
    double right[3], up[3], back[3];
    camera_axes(right, up, back);
    /* Row-major camera_to_world: the columns are the camera's axes and
     * its position (Blender's matrix_world). */
    double *m = camera->camera_to_world;
    for (int r = 0; r < 3; ++r) {
        m[4 * r + 0] = right[r];
        m[4 * r + 1] = up[r];
        m[4 * r + 2] = back[r];
        m[4 * r + 3] = camera_eye[r];
    }
    m[12] = m[13] = m[14] = 0.0;
    m[15] = 1.0;
    camera->type = SUNLIT_CAMERA_PERSPECTIVE;
    camera->focal_length_mm = camera_focal_mm;
    camera->sensor_width_mm = camera_sensor_mm;
    camera->sensor_fit = SUNLIT_SENSOR_FIT_AUTO;
    camera->clip_start = 0.01;
    camera->clip_end = 1.0e4;
}

void probe_pixel_ray(int width, int height, double px, double py, double origin[3],
                     double direction[3])
{
    double right[3], up[3], back[3];
    camera_axes(right, up, back);
    /* The sensor's width spans the larger side (SENSOR_FIT_AUTO); the
     * image plane at the focal length, in millimetres. */
    double larger = width > height ? width : height;
    double x = (px - 0.5 * width) / larger * camera_sensor_mm;
    double y = (0.5 * height - py) / larger * camera_sensor_mm;
    for (int i = 0; i < 3; ++i) {
        origin[i] = camera_eye[i];
        direction[i] = x * right[i] + y * up[i] - camera_focal_mm * back[i];
    }
    normalize(direction);
}

int probe_sphere_mesh(int segments, int rings, probe_mesh *mesh)
{
    memset(mesh, 0, sizeof *mesh);
    if (segments < 3 || rings < 2)
        return -1;
    int64_t vertices = (int64_t)(rings - 1) * segments + 2;
    int64_t triangles = 2 * (int64_t)segments * (rings - 1);
    mesh->positions = malloc((size_t)vertices * 3 * sizeof(float));
    mesh->normals = malloc((size_t)vertices * 3 * sizeof(float));
    mesh->indices = malloc((size_t)triangles * 3 * sizeof(uint32_t));
    if (!mesh->positions || !mesh->normals || !mesh->indices) {
        probe_mesh_free(mesh);
        return -1;
    }
    const double pi = 3.14159265358979323846;
    float *p = mesh->positions;
    /* Vertex 0 the north pole, then rings 1 .. rings-1 of `segments` each,
     * then the south pole. */
    *p++ = 0.0f, *p++ = 0.0f, *p++ = 1.0f;
    for (int ring = 1; ring < rings; ++ring) {
        double theta = pi * ring / rings;
        for (int s = 0; s < segments; ++s) {
            double phi = 2.0 * pi * s / segments;
            *p++ = (float)(sin(theta) * cos(phi));
            *p++ = (float)(sin(theta) * sin(phi));
            *p++ = (float)cos(theta);
        }
    }
    *p++ = 0.0f, *p++ = 0.0f, *p++ = -1.0f;
    /* On a unit sphere at the origin the normal is the position. */
    memcpy(mesh->normals, mesh->positions, (size_t)vertices * 3 * sizeof(float));

    uint32_t *t = mesh->indices;
    uint32_t south = (uint32_t)(vertices - 1);
#define RING_VERTEX(ring, s) ((uint32_t)(1 + ((ring) - 1) * segments + ((s) % segments)))
    for (int s = 0; s < segments; ++s) {
        /* Counter-clockwise seen from outside: around +Z with phi growing. */
        *t++ = 0, *t++ = RING_VERTEX(1, s), *t++ = RING_VERTEX(1, s + 1);
    }
    for (int ring = 1; ring < rings - 1; ++ring) {
        for (int s = 0; s < segments; ++s) {
            uint32_t a = RING_VERTEX(ring, s), b = RING_VERTEX(ring, s + 1);
            uint32_t c = RING_VERTEX(ring + 1, s), d = RING_VERTEX(ring + 1, s + 1);
            *t++ = a, *t++ = c, *t++ = d;
            *t++ = a, *t++ = d, *t++ = b;
        }
    }
    for (int s = 0; s < segments; ++s)
        *t++ = RING_VERTEX(rings - 1, s), *t++ = south, *t++ = RING_VERTEX(rings - 1, s + 1);
#undef RING_VERTEX
    mesh->vertex_count = vertices;
    mesh->triangle_count = triangles;
    return 0;
}

void probe_mesh_free(probe_mesh *mesh)
{
    free(mesh->positions);
    free(mesh->normals);
    free(mesh->indices);
    memset(mesh, 0, sizeof *mesh);
}

static sunlit_status add_material(sunlit_scene *scene, const sunlit_material_params *params,
                                  int *index)
{
    sunlit_material *material = NULL;
    sunlit_status status = sunlit_material_create(params, &material);
    if (status == SUNLIT_OK)
        status = sunlit_scene_add_material(scene, material, index);
    sunlit_material_destroy(material); /* the scene retained it */
    return status;
}

/* The three materials and the ground's (the grey one): indices 0 grey,
 * 1 chrome, 2 car paint. */
static sunlit_status add_materials(sunlit_scene *scene, int paint_nodes[3])
{
    sunlit_material_params grey;
    sunlit_material_params_init(&grey);
    grey.type = SUNLIT_MATERIAL_LAMBERT;
    grey.color_rgb[0] = grey.color_rgb[1] = grey.color_rgb[2] = PROBE_GREY_ALBEDO;
    int index = 0;
    sunlit_status status = add_material(scene, &grey, &index);
    if (status != SUNLIT_OK)
        return status;

    /* Chrome: a smooth conductor (roughness 0, a delta mirror) with
     * chromium's complex index. */
    sunlit_material_params chrome;
    sunlit_material_params_init(&chrome);
    chrome.type = SUNLIT_MATERIAL_CONDUCTOR;
    chrome.roughness = 0.0;
    chrome.fresnel_schlick = 0;
    status = sunlit_metal_ior(SUNLIT_METAL_CHROMIUM, chrome.ior_n, chrome.ior_k);
    if (status == SUNLIT_OK)
        status = add_material(scene, &chrome, &index);
    if (status != SUNLIT_OK)
        return status;

    /* Car paint: the library's layered model (clear coat over a base and
     * flakes, docs/brdf.md) baked into a table at its default nodes, which
     * keep the albedo within 1% of the model. The coat is part of the
     * model, so the table is the whole paint. A deep red metallic base. */
    sunlit_brdf_model_params paint;
    sunlit_brdf_model_params_init(&paint);
    paint.model = SUNLIT_BRDF_CAR_PAINT;
    paint.albedo_rgb[0] = 0.50;
    paint.albedo_rgb[1] = 0.03;
    paint.albedo_rgb[2] = 0.05;
    int nodes[3] = {0, 0, 0};
    status = sunlit_brdf_bake_default_nodes(SUNLIT_BRDF_CAR_PAINT, &nodes[0], &nodes[1],
                                            &nodes[2]);
    sunlit_brdf *table = NULL;
    if (status == SUNLIT_OK)
        status = sunlit_brdf_bake(&paint, nodes[0], nodes[1], nodes[2], &table);
    if (status != SUNLIT_OK)
        return status;
    sunlit_material_params tabular;
    sunlit_material_params_init(&tabular);
    tabular.type = SUNLIT_MATERIAL_TABLE;
    tabular.table = table;
    status = add_material(scene, &tabular, &index);
    sunlit_brdf_destroy(table); /* the material retained it */
    if (paint_nodes)
        memcpy(paint_nodes, nodes, sizeof nodes);
    return status;
}

static void translation(const double offset[3], double scale, double m[16])
{
    memset(m, 0, 16 * sizeof(double));
    for (int i = 0; i < 3; ++i) {
        m[5 * i] = scale;
        m[4 * i + 3] = offset[i];
    }
    m[15] = 1.0;
}

sunlit_status probe_scene_build(sunlit_scene *scene, int paint_nodes[3])
{
    sunlit_status status = add_materials(scene, paint_nodes);
    if (status != SUNLIT_OK)
        return status;

    probe_mesh sphere;
    if (probe_sphere_mesh(sphere_segments, sphere_rings, &sphere))
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    /* One mesh per sphere: the material index belongs to the mesh. */
    for (int k = 0; k < PROBE_SPHERE_COUNT && status == SUNLIT_OK; ++k) {
        sunlit_mesh_params mesh;
        sunlit_mesh_params_init(&mesh);
        mesh.vertex_count = sphere.vertex_count;
        mesh.positions = sphere.positions;
        mesh.triangle_count = sphere.triangle_count;
        mesh.indices = sphere.indices;
        mesh.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
        mesh.normals = sphere.normals;
        mesh.material = (uint32_t)k;
        int mesh_id = -1, instance_id = -1;
        double m[16];
        translation(probe_spheres[k].center, probe_spheres[k].radius, m);
        status = sunlit_scene_add_mesh(scene, &mesh, &mesh_id);
        if (status == SUNLIT_OK)
            status = sunlit_scene_add_instance(scene, mesh_id, m, &instance_id);
    }
    probe_mesh_free(&sphere);
    if (status != SUNLIT_OK)
        return status;

    /* The ground: two triangles, counter-clockwise seen from above (+Z). */
    const float h = (float)ground_half_size_m;
    const float positions[12] = {-h, -h, 0.0f, h, -h, 0.0f, h, h, 0.0f, -h, h, 0.0f};
    const uint32_t indices[6] = {0, 1, 2, 0, 2, 3};
    sunlit_mesh_params ground;
    sunlit_mesh_params_init(&ground);
    ground.vertex_count = 4;
    ground.positions = positions;
    ground.triangle_count = 2;
    ground.indices = indices;
    ground.material = PROBE_GREY_SPHERE; /* the grey Lambert */
    int mesh_id = -1, instance_id = -1;
    double identity[16];
    const double origin[3] = {0.0, 0.0, 0.0};
    translation(origin, 1.0, identity);
    status = sunlit_scene_add_mesh(scene, &ground, &mesh_id);
    if (status == SUNLIT_OK)
        status = sunlit_scene_add_instance(scene, mesh_id, identity, &instance_id);
    return status;
}

/* A grey-sphere pixel: its luminance and how far its normal faces the
 * light (the key the lit side is chosen by). */
typedef struct grey_pixel {
    double luminance, facing;
    double variance; /* of the luminance's mean */
} grey_pixel;

static int compare_facing(const void *a, const void *b)
{
    double x = ((const grey_pixel *)a)->facing, y = ((const grey_pixel *)b)->facing;
    return (x > y) - (x < y);
}

/* The direction the light comes from as the sphere shows it: the slope b
 * of the least-squares fit luminance = a + b . normal over the pixels. A
 * Lambertian surface's irradiance is, to first order in spherical
 * harmonics, exactly of that form (Ramamoorthi and Hanrahan 2001, "An
 * efficient representation for irradiance environment maps": the l <= 1
 * terms), b pointing to the light's side. The fit, not the plain
 * luminance-weighted mean of the normals, because the visible normals
 * lean towards the camera: their own mean would tilt the side that way.
 * A fit over all pixels: its noise is that of a mean over the sphere. */
static void light_side(const grey_pixel *found, const double (*normals)[3], int64_t n,
                       double b[3])
{
    double mean_n[3] = {0.0, 0.0, 0.0}, mean_y = 0.0;
    for (int64_t i = 0; i < n; ++i) {
        mean_y += found[i].luminance / (double)n;
        for (int c = 0; c < 3; ++c)
            mean_n[c] += normals[i][c] / (double)n;
    }
    double cov[3][3] = {{0.0}}, cross[3] = {0.0, 0.0, 0.0};
    for (int64_t i = 0; i < n; ++i) {
        double d[3] = {normals[i][0] - mean_n[0], normals[i][1] - mean_n[1],
                       normals[i][2] - mean_n[2]};
        for (int r = 0; r < 3; ++r) {
            cross[r] += d[r] * (found[i].luminance - mean_y);
            for (int c = 0; c < 3; ++c)
                cov[r][c] += d[r] * d[c];
        }
    }
    /* Solve cov b = cross by Cramer's rule; the normals of a cap of the
     * sphere span all three directions, so cov is regular unless the
     * sphere shows a handful of pixels, when the covariance alone (b's
     * direction without the correction for the normals' spread) is used. */
    double det = cov[0][0] * (cov[1][1] * cov[2][2] - cov[1][2] * cov[2][1]) -
                 cov[0][1] * (cov[1][0] * cov[2][2] - cov[1][2] * cov[2][0]) +
                 cov[0][2] * (cov[1][0] * cov[2][1] - cov[1][1] * cov[2][0]);
    double scale = cov[0][0] + cov[1][1] + cov[2][2];
    if (!(fabs(det) > 1e-9 * scale * scale * scale)) {
        for (int c = 0; c < 3; ++c)
            b[c] = cross[c];
        return;
    }
    for (int k = 0; k < 3; ++k) {
        double m[3][3];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                m[r][c] = c == k ? cross[r] : cov[r][c];
        b[k] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
               det;
    }
}

/* Whether the ray meets the sphere of centre c and radius `inner`; if so,
 * the unit normal in *n of the sphere of the same centre and radius
 * `outer` where the ray first hits it (the rendered sphere). */
static int ray_hits_sphere(const double o[3], const double d[3], const double c[3],
                           double inner, double outer, double n[3])
{
    double oc[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
    double b = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2];
    double oc2 = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2];
    if (!(b < 0.0 && b * b - (oc2 - inner * inner) > 0.0))
        return 0;
    double t = -b - sqrt(b * b - (oc2 - outer * outer));
    for (int i = 0; i < 3; ++i)
        n[i] = (oc[i] + t * d[i]) / outer;
    return 1;
}

void probe_grey_sphere_levels(int width, int height, const float *rgb, int channels,
                              const float *albedo, const float *normal, const float *variance,
                              probe_grey_levels *levels)
{
    memset(levels, 0, sizeof *levels);
    const probe_sphere *grey = &probe_spheres[PROBE_GREY_SPHERE];
    size_t capacity = (size_t)width * (size_t)height;
    grey_pixel *found = malloc(capacity * sizeof *found);
    double (*normals)[3] = malloc(capacity * sizeof *normals);
    if (!found || !normals) {
        free(found);
        free(normals);
        return;
    }
    int64_t n = 0;
    double all = 0.0, all_variance = 0.0;
    for (int py = 0; py < height; ++py) {
        for (int px = 0; px < width; ++px) {
            double o[3], d[3], sphere_normal[3];
            probe_pixel_ray(width, height, px + 0.5, py + 0.5, o, d);
            if (!ray_hits_sphere(o, d, grey->center, 0.9 * grey->radius, grey->radius,
                                 sphere_normal))
                continue;
            ++levels->pixels_expected;
            /* The render must agree: the grey card's albedo (the ground has
             * it too) and the sphere's normal there (the ground's is +Z). */
            const float *a = albedo + 3 * ((int64_t)py * width + px);
            const float *m = normal + 3 * ((int64_t)py * width + px);
            double cosine = sphere_normal[0] * m[0] + sphere_normal[1] * m[1] +
                            sphere_normal[2] * m[2];
            int is_grey = cosine > 0.9;
            for (int c = 0; c < 3; ++c)
                is_grey = is_grey && fabs(a[c] - PROBE_GREY_ALBEDO) < 0.02;
            const float *p = rgb + (int64_t)channels * ((int64_t)py * width + px);
            double y = sunlit_luminance(p); /* ITU-R BT.709, as everywhere in Sunlit */
            if (!is_grey || !isfinite(y))
                continue;
            found[n].luminance = y;
            /* The luminance's variance from the channels': the channels of
             * a grey surface move together, so their standard errors add
             * (the weighted sum, squared), an upper bound whatever their
             * correlation. */
            const float *v = variance + 3 * ((int64_t)py * width + px);
            const float channel_sd[3] = {sqrtf(fmaxf(v[0], 0.0f)), sqrtf(fmaxf(v[1], 0.0f)),
                                         sqrtf(fmaxf(v[2], 0.0f))};
            double sd = sunlit_luminance(channel_sd);
            found[n].variance = sd * sd;
            for (int c = 0; c < 3; ++c)
                normals[n][c] = sphere_normal[c];
            all += y;
            all_variance += found[n].variance;
            ++n;
        }
    }
    if (n > 0) {
        /* The lit side: the half of the pixels whose (exact, geometric)
         * normal faces the light's side most (light_side). Choosing them by their own
         * noisy values instead would pick the pixels that drew bright
         * samples, and read a noisy render brighter than a clean one of
         * the same light. */
        double toward_light[3];
        light_side(found, normals, n, toward_light);
        for (int64_t i = 0; i < n; ++i)
            found[i].facing = normals[i][0] * toward_light[0] +
                              normals[i][1] * toward_light[1] +
                              normals[i][2] * toward_light[2];
        qsort(found, (size_t)n, sizeof *found, compare_facing);
        int64_t half = n / 2;
        double lit = 0.0, lit_variance = 0.0;
        for (int64_t i = half; i < n; ++i) {
            lit += found[i].luminance;
            lit_variance += found[i].variance;
        }
        levels->mean = all / (double)n;
        levels->lit_mean = lit / (double)(n - half);
        levels->mean_error = sqrt(all_variance) / (double)n;
        levels->lit_mean_error = sqrt(lit_variance) / (double)(n - half);
        levels->pixels = n;
    }
    free(found);
    free(normals);
}
