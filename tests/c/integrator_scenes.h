/*
 * integrator_scenes.h — what the integrator's white-box tests share: small
 * scenes built through the public API (triangles oriented by construction,
 * so "front" is known), camera rays made by hand (no render module), and
 * the statistics of an estimate (mean, standard error) from which every
 * tolerance is derived.
 */
#ifndef SUNLIT_TEST_INTEGRATOR_SCENES_H
#define SUNLIT_TEST_INTEGRATOR_SCENES_H

#include "render/integrator.h"
#include "render/ray_record.h"
#include "scene/scene.h"

#include "check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define IT_PI 3.14159265358979323846

/* ---- statistics --------------------------------------------------------------- */

typedef struct it_stat {
    double sum, sum2;
    int64_t n;
} it_stat;

static inline void it_stat_add(it_stat *s, double x)
{
    s->sum += x;
    s->sum2 += x * x;
    ++s->n;
}

static inline double it_mean(const it_stat *s)
{
    return s->n ? s->sum / (double)s->n : 0.0;
}

/* Unbiased sample variance of one sample. */
static inline double it_variance(const it_stat *s)
{
    if (s->n < 2)
        return 0.0;
    double m = it_mean(s);
    double v = (s->sum2 - (double)s->n * m * m) / (double)(s->n - 1);
    return v > 0.0 ? v : 0.0;
}

/* Standard error of the mean. */
static inline double it_stderr(const it_stat *s)
{
    return s->n ? sqrt(it_variance(s) / (double)s->n) : 0.0;
}

/* ---- materials ------------------------------------------------------------------ */

static inline sunlit_material *it_lambert(double rho, double emission)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    for (int k = 0; k < 3; ++k) {
        p.color_rgb[k] = rho;
        p.emission_rgb[k] = emission;
    }
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(&p, &m));
    return m;
}

/* A GGX conductor with Schlick's F0 = f0 (1: F = 1 at every angle). */
static inline sunlit_material *it_conductor(double alpha, double f0)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.fresnel_schlick = 1;
    p.roughness = alpha;
    for (int k = 0; k < 3; ++k)
        p.color_rgb[k] = f0;
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(&p, &m));
    return m;
}

/* ---- meshes: unshared triangles, each oriented by a rule ----------------------- */

typedef struct it_mesh {
    float *positions; /* 9 per triangle */
    float *normals;   /* 9 per triangle, or NULL */
    uint32_t *materials;
    int64_t count, capacity;
} it_mesh;

static inline void it_mesh_free(it_mesh *m)
{
    free(m->positions);
    free(m->normals);
    free(m->materials);
    memset(m, 0, sizeof *m);
}

/* Append triangle (a, b, c) wound so that its front faces `towards`
 * (a direction): counter-clockwise seen from there. */
static inline void it_mesh_triangle(it_mesh *m, const double a[3], const double b[3],
                                    const double c[3], const double towards[3],
                                    uint32_t material)
{
    if (m->count == m->capacity) {
        m->capacity = m->capacity ? 2 * m->capacity : 64;
        m->positions = realloc(m->positions, (size_t)m->capacity * 9 * sizeof(float));
        m->materials = realloc(m->materials, (size_t)m->capacity * sizeof(uint32_t));
    }
    double e1[3], e2[3], n[3];
    for (int k = 0; k < 3; ++k) {
        e1[k] = b[k] - a[k];
        e2[k] = c[k] - a[k];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    int flip = n[0] * towards[0] + n[1] * towards[1] + n[2] * towards[2] < 0.0;
    const double *v[3] = {a, flip ? c : b, flip ? b : c};
    float *p = m->positions + 9 * m->count;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k)
            p[3 * i + k] = (float)v[i][k];
    m->materials[m->count] = material;
    ++m->count;
}

/* An axis-aligned rectangle: normal axis `axis` at coordinate `at`, the
 * other two from lo to hi, facing `facing` (+1 or -1 along the axis). */
static inline void it_mesh_rectangle(it_mesh *m, int axis, double at, const double lo[2],
                                     const double hi[2], int facing, uint32_t material)
{
    int u = (axis + 1) % 3, v = (axis + 2) % 3;
    double q[4][3];
    for (int i = 0; i < 4; ++i) {
        q[i][axis] = at;
        q[i][u] = (i == 1 || i == 2) ? hi[0] : lo[0];
        q[i][v] = (i >= 2) ? hi[1] : lo[1];
    }
    double t[3] = {0.0, 0.0, 0.0};
    t[axis] = facing;
    it_mesh_triangle(m, q[0], q[1], q[2], t, material);
    it_mesh_triangle(m, q[0], q[2], q[3], t, material);
}

/* An axis-aligned box, faces outward (inward 0) or inward (1); face f
 * (axis f / 2, side f % 2: 0 low, 1 high) gets materials[f]. */
static inline void it_mesh_box(it_mesh *m, const double lo[3], const double hi[3], int inward,
                               const uint32_t materials[6])
{
    for (int f = 0; f < 6; ++f) {
        int axis = f / 2, high = f % 2;
        int u = (axis + 1) % 3, v = (axis + 2) % 3;
        double l2[2] = {lo[u], lo[v]}, h2[2] = {hi[u], hi[v]};
        int facing = (high ? 1 : -1) * (inward ? -1 : 1);
        it_mesh_rectangle(m, axis, high ? hi[axis] : lo[axis], l2, h2, facing, materials[f]);
    }
}

/* A UV sphere (convex: its rings' quads are planar trapezoids), faces
 * outward; smooth 1 adds per-vertex normals (radial). */
static inline void it_mesh_sphere(it_mesh *m, const double centre[3], double radius, int rings,
                                  int segments, int smooth, uint32_t material)
{
    int64_t first = m->count;
    for (int i = 0; i < rings; ++i) {
        for (int j = 0; j < segments; ++j) {
            double p[4][3];
            for (int c = 0; c < 4; ++c) {
                int ii = i + (c >= 2), jj = j + (c == 1 || c == 2);
                double th = IT_PI * ii / rings, ph = 2.0 * IT_PI * jj / segments;
                p[c][0] = centre[0] + radius * sin(th) * cos(ph);
                p[c][1] = centre[1] + radius * sin(th) * sin(ph);
                p[c][2] = centre[2] + radius * cos(th);
            }
            double mid[3];
            for (int k = 0; k < 3; ++k)
                mid[k] = (p[0][k] + p[1][k] + p[2][k] + p[3][k]) / 4.0 - centre[k];
            if (i > 0)
                it_mesh_triangle(m, p[0], p[1], p[2], mid, material);
            if (i < rings - 1)
                it_mesh_triangle(m, p[0], p[2], p[3], mid, material);
        }
    }
    if (!smooth)
        return;
    m->normals = realloc(m->normals, (size_t)m->capacity * 9 * sizeof(float));
    for (int64_t t = 0; t < first; ++t) {
        /* Earlier triangles: flat, their face normal at every corner. */
        const float *q = m->positions + 9 * t;
        float e1[3] = {q[3] - q[0], q[4] - q[1], q[5] - q[2]};
        float e2[3] = {q[6] - q[0], q[7] - q[1], q[8] - q[2]};
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                      e1[0] * e2[1] - e1[1] * e2[0]};
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                m->normals[9 * t + 3 * i + k] = n[k];
    }
    for (int64_t t = first; t < m->count; ++t)
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                m->normals[9 * t + 3 * i + k] =
                    (float)((m->positions[9 * t + 3 * i + k] - centre[k]) / radius);
}

static const double it_identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

/* Add the mesh to the scene with one instance of `transform` (NULL =
 * identity). */
static inline void it_scene_add(sunlit_scene *scene, const it_mesh *m, const double *transform)
{
    uint32_t *indices = malloc((size_t)m->count * 3 * sizeof *indices);
    for (int64_t i = 0; i < 3 * m->count; ++i)
        indices[i] = (uint32_t)i;
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = 3 * m->count;
    p.positions = m->positions;
    p.triangle_count = m->count;
    p.indices = indices;
    p.material_indices = m->materials;
    if (m->normals) {
        p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
        p.normals = m->normals;
    }
    int mesh = -1, instance = -1;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, &mesh));
    CHECK_OK(sunlit_scene_add_instance(scene, mesh, transform ? transform : it_identity,
                                       &instance));
    free(indices);
}

/* A scene with materials (retained by it; the handles are released here). */
static inline sunlit_scene *it_scene(sunlit_material **materials, int count)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    for (int i = 0; i < count; ++i) {
        int index = -1;
        CHECK_OK(sunlit_scene_add_material(scene, materials[i], &index));
        sunlit_material_destroy(materials[i]);
    }
    return scene;
}

static inline sunlit_environment *it_environment(const sunlit_image *map,
                                                 const sunlit_extraction *extraction,
                                                 int use_extraction, double strength)
{
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    p.use_extraction = use_extraction;
    p.strength = strength;
    sunlit_environment *env = NULL;
    CHECK_OK(sunlit_environment_create(map, extraction, &p, &env));
    return env;
}

/* A sun lamp shining from the unit direction `from` with irradiance
 * `irradiance` (grey) and angular diameter `diameter_deg` (0 = delta). */
static inline void it_sun_lamp(sunlit_scene *scene, const double from[3], double irradiance,
                               double diameter_deg)
{
    sunlit_lamp_params p;
    sunlit_lamp_params_init(&p);
    p.type = SUNLIT_LAMP_SUN;
    /* The lamp's +Z axis towards the sun: any rotation taking z to `from`. */
    double z[3] = {from[0], from[1], from[2]};
    double a[3] = {fabs(z[0]) < 0.9 ? 1.0 : 0.0, fabs(z[0]) < 0.9 ? 0.0 : 1.0, 0.0};
    double x[3] = {a[1] * z[2] - a[2] * z[1], a[2] * z[0] - a[0] * z[2], a[0] * z[1] - a[1] * z[0]};
    double n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int k = 0; k < 3; ++k)
        x[k] /= n;
    double y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]};
    double m[16] = {x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, 0, 0, 0, 1};
    memcpy(p.lamp_to_world, m, sizeof m);
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    p.power = irradiance;
    p.angle_deg = diameter_deg;
    int id = -1;
    CHECK_OK(sunlit_scene_add_lamp(scene, &p, &id));
}

/* ---- tracing -------------------------------------------------------------------- */

typedef struct it_ray {
    float origin[3], direction[3];
} it_ray;

/* Orthographic rays: a grid of nx x ny origins on the rectangle centred at
 * `centre` spanned by half-extents along unit u and v, all along `dir`. */
static inline it_ray *it_ortho_rays(const double centre[3], const double u[3], const double v[3],
                                    const double dir[3], int nx, int ny)
{
    it_ray *r = malloc((size_t)nx * ny * sizeof *r);
    double dn = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            double a = (2.0 * (x + 0.5) / nx - 1.0), b = (2.0 * (y + 0.5) / ny - 1.0);
            it_ray *q = &r[(size_t)y * nx + x];
            for (int k = 0; k < 3; ++k) {
                q->origin[k] = (float)(centre[k] + a * u[k] + b * v[k]);
                q->direction[k] = (float)(dir[k] / dn);
            }
        }
    return r;
}

/* Pinhole rays from `eye` towards `target`: nx x ny pixels over a
 * horizontal field of view fov_deg, +z up. */
static inline it_ray *it_pinhole_rays(const double eye[3], const double target[3], double fov_deg,
                                      int nx, int ny)
{
    double f[3], r[3], u[3], up[3] = {0.0, 0.0, 1.0};
    double n = 0.0;
    for (int k = 0; k < 3; ++k) {
        f[k] = target[k] - eye[k];
        n += f[k] * f[k];
    }
    n = sqrt(n);
    for (int k = 0; k < 3; ++k)
        f[k] /= n;
    r[0] = f[1] * up[2] - f[2] * up[1];
    r[1] = f[2] * up[0] - f[0] * up[2];
    r[2] = f[0] * up[1] - f[1] * up[0];
    n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (int k = 0; k < 3; ++k)
        r[k] /= n;
    u[0] = r[1] * f[2] - r[2] * f[1];
    u[1] = r[2] * f[0] - r[0] * f[2];
    u[2] = r[0] * f[1] - r[1] * f[0];
    double half = tan(0.5 * fov_deg * IT_PI / 180.0);
    it_ray *rays = malloc((size_t)nx * ny * sizeof *rays);
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            double a = half * (2.0 * (x + 0.5) / nx - 1.0);
            double b = half * (2.0 * (y + 0.5) / ny - 1.0) * ny / nx;
            double d[3], dn = 0.0;
            for (int k = 0; k < 3; ++k) {
                d[k] = f[k] + a * r[k] - b * u[k];
                dn += d[k] * d[k];
            }
            dn = sqrt(dn);
            it_ray *q = &rays[(size_t)y * nx + x];
            for (int k = 0; k < 3; ++k) {
                q->origin[k] = (float)eye[k];
                q->direction[k] = (float)(d[k] / dn);
            }
        }
    return rays;
}

/* Per ray: the statistics of the luminance of spp paths, and the sums of
 * the depth and source books. */
typedef struct it_pixel {
    it_stat y;
    double alpha;
    double covered; /* share of camera rays that scattered on a surface (first_hit) */
    double by_depth[SUNLIT__MAX_DEPTHS];
    double by_source[SUNLIT__SOURCE_KINDS];
    float albedo[3], normal[3];
    int bad_books; /* paths whose books did not sum to their luminance */
} it_pixel;

/* The sampler it_trace draws with (SUNLIT__SAMPLER_*): test_integrator
 * runs once with each (its --sobol run: the estimators stay unbiased, and
 * the tolerances, from the sample variance, only grow conservative). */
static int it_sampler = SUNLIT__SAMPLER_INDEPENDENT;

static inline void it_trace(const sunlit_scene *scene, const sunlit__integrator_params *ip,
                            const it_ray *rays, int count, int spp, uint64_t seed,
                            it_pixel *pixels, sunlit__integrator_thread *thread)
{
    sunlit__integrator_thread local = {0, 0, NULL};
    if (!thread)
        thread = &local;
    for (int i = 0; i < count; ++i) {
        it_pixel *px = &pixels[i];
        memset(px, 0, sizeof *px);
        for (int s = 0; s < spp; ++s) {
            sunlit__sampler sampler;
            sunlit__sampler_start_kind(&sampler, it_sampler, (uint32_t)i, 0, (uint32_t)s, seed);
            sunlit__path_result r;
            sunlit__integrate(scene, ip, rays[i].origin, rays[i].direction, 0.0f, INFINITY,
                              &sampler, thread, &r);
            double y = sunlit__luminance_f(r.radiance);
            it_stat_add(&px->y, y);
            px->alpha += r.alpha / spp;
            px->covered += (double)r.first_hit / spp;
            double bd = 0.0, bs = 0.0;
            for (int d = 0; d < SUNLIT__MAX_DEPTHS; ++d) {
                px->by_depth[d] += r.energy_by_depth[d];
                bd += r.energy_by_depth[d];
            }
            for (int k = 0; k < SUNLIT__SOURCE_KINDS; ++k) {
                px->by_source[k] += r.energy_by_source[k];
                bs += r.energy_by_source[k];
            }
            if (fabs(bd - y) > 1e-5 * y + 1e-30 || fabs(bs - y) > 1e-5 * y + 1e-30)
                ++px->bad_books;
            if (s == 0) {
                memcpy(px->albedo, r.albedo, sizeof px->albedo);
                memcpy(px->normal, r.normal, sizeof px->normal);
            }
        }
    }
}

/* The integrator's parameters for the tests: every field not named here 0
 * (no ray footprint, an opaque film), and the renders' default light tree. */
static inline sunlit__integrator_params it_params(int max_bounces, sunlit__strategy strategy)
{
    sunlit__integrator_params p;
    memset(&p, 0, sizeof p);
    p.max_bounces = max_bounces;
    p.rr_start_bounce = 3;
    p.strategy = strategy;
    p.light_tree = 1;
    return p;
}

#endif
