/*
 * test_light_path_controls.c — Cycles' Light Paths > Clamping and Caustics
 * (sunlit_render_params clamp_direct, clamp_indirect, filter_glossy,
 * caustics_reflective, caustics_refractive), white-box for the blur:
 *   - sunlit__material_blur: a smooth and a rough conductor, glass and a
 *     coat take alpha >= the floor along each axis (an anisotropic lobe's
 *     axes apart, as Cycles' bsdf_blur), rougher lobes and the other nodes
 *     are shared, not copied; nothing smoother, a floor under 1e-3 or a
 *     full storage give the material itself;
 *   - Clamp Direct: a Lambert plane under a delta sun (every pixel rho E
 *     cos / pi) renders exactly the clamp where it is below that, and the
 *     camera-seen background too; Clamp Indirect leaves both bit for bit;
 *   - Clamp Indirect in an open box under a uniform sky: the direct depths'
 *     energies bit for bit, the indirect ones' cut to the clamp;
 *   - Caustics: a ground beside a smooth mirror wall and under a rough
 *     glass sheet, under a sun; with Reflective and Refractive off, the
 *     ground is bit for bit the render with both black Lambert (a skipped
 *     lobe ends the path as a black one does), and brighter with them on;
 *     with Refractive off alone, the mirror's caustic stays, the glass's
 *     goes;
 *   - Filter Glossy 1 beside the mirror alone: its caustic on the ground
 *     (found by BSDF sampling alone without it: the sun's 2 degree disc
 *     off a delta mirror) keeps most of its light (over 60 %: the blurred
 *     lobe sends some of it above the horizon, as Cycles' does) and loses
 *     nearly all its noise (the variance 100x less at least); with
 *     max_bounces 0 nothing is blurred (the first surface never is): bit
 *     for bit;
 *   - bad values are refused naming the field.
 */
#include "check.h"
#include "material/material.h"
#include "scene_parts.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static sunlit_material *mirror(double roughness)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.fresnel_schlick = 1;
    p.roughness = roughness;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    return parts_material(&p);
}

static sunlit_material *glass(double roughness)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_DIELECTRIC;
    p.ior = 1.5;
    p.roughness = roughness;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    return parts_material(&p);
}

/* ---- the blur ------------------------------------------------------------------ */

static void test_blur(void)
{
    sunlit_material *smooth = mirror(0.0), *rough = mirror(0.5), *base = parts_lambert(0.5);
    sunlit_material *clear = glass(0.0);
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_MIX;
    p.base = base;
    p.second = smooth;
    p.mix_weight = 0.5;
    sunlit_material *mix = parts_material(&p);
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_COAT;
    p.base = base;
    p.roughness = 0.0;
    p.ior = 1.5;
    sunlit_material *coat = parts_material(&p);
    if (!smooth || !rough || !base || !clear || !mix || !coat)
        goto done;
    sunlit__bsdf_storage st;

    /* A delta mirror turns rough: one copy, alpha the floor. */
    st.used = 0;
    const sunlit__material *m = sunlit__material_node(smooth);
    const sunlit__material *b = sunlit__material_blur(m, 0.3f, &st);
    CHECK(b != m && st.used == 1 && b->alpha == 0.3f && b->aspect == 1.0f);
    CHECK(m->alpha == 0.0f); /* the shared material is untouched */
    /* The blurred mirror evaluates as a conductor made with alpha 0.3. */
    sunlit_material *made = mirror(0.3);
    if (made) {
        const float wo[3] = {0.3f, 0.1f, 0.948683f}, wi[3] = {-0.2f, 0.3f, 0.932738f};
        float got[3], want[3];
        sunlit__material_eval(b, wo, wi, got);
        sunlit__material_eval(sunlit__material_node(made), wo, wi, want);
        CHECK(got[0] > 0.0f && got[0] == want[0] && got[1] == want[1] && got[2] == want[2]);
        CHECK(sunlit__material_pdf(b, wo, wi) ==
              sunlit__material_pdf(sunlit__material_node(made), wo, wi));
        sunlit_material_destroy(made);
    }

    /* Rougher than the floor: the material itself, nothing copied. */
    st.used = 0;
    m = sunlit__material_node(rough);
    CHECK(sunlit__material_blur(m, 0.3f, &st) == m && st.used == 0);
    /* A floor under the library's smallest rough alpha: no blur. */
    m = sunlit__material_node(smooth);
    CHECK(sunlit__material_blur(m, 5e-4f, &st) == m && st.used == 0);

    /* Glass: its one alpha raised (reflection and refraction). */
    st.used = 0;
    b = sunlit__material_blur(sunlit__material_node(clear), 0.2f, &st);
    CHECK(st.used == 1 && b->kind == SUNLIT__MAT_DIELECTRIC && b->alpha == 0.2f);

    /* A mix: the mix and its mirror copied, the Lambert shared. */
    st.used = 0;
    m = sunlit__material_node(mix);
    b = sunlit__material_blur(m, 0.25f, &st);
    CHECK(b != m && st.used == 2 && b->base == m->base && b->second != m->second &&
          b->second->alpha == 0.25f && b->weight == m->weight);

    /* A coat: its lobe raised, its albedo table its own roughness's (as
     * Cycles blurs after the layering weights), the base shared. */
    st.used = 0;
    m = sunlit__material_node(coat);
    b = sunlit__material_blur(m, 0.4f, &st);
    CHECK(st.used == 1 && b->alpha == 0.4f && b->base == m->base &&
          memcmp(b->coat_albedo, m->coat_albedo, sizeof m->coat_albedo) == 0);

    /* A node already this hit's copy is changed in place. */
    b = sunlit__material_blur(b, 0.6f, &st);
    CHECK(st.used == 1 && b == &st.nodes[0] && b->alpha == 0.6f);

    /* Anisotropic: each axis floored apart (alpha_x 0.05 -> 0.1, alpha_y
     * 0.2 stays), so alpha = sqrt(0.1 x 0.2) and aspect sqrt(0.2 / 0.1). */
    sunlit__material aniso = *sunlit__material_node(rough);
    aniso.alpha = 0.1f;
    aniso.aspect = 2.0f;
    st.used = 0;
    b = sunlit__material_blur(&aniso, 0.1f, &st);
    CHECK_NEAR(b->alpha, sqrt(0.02), 1e-6);
    CHECK_NEAR(b->aspect, sqrt(2.0), 1e-6);
    CHECK_NEAR(b->alpha / b->aspect, 0.1, 1e-6);
    CHECK_NEAR(b->alpha * b->aspect, 0.2, 1e-6);

    /* A full storage: no room for a copy, the lobe stays as it is. */
    st.used = SUNLIT__MAX_BOUND_NODES;
    m = sunlit__material_node(smooth);
    CHECK(sunlit__material_blur(m, 0.3f, &st) == m);
done:
    sunlit_material_destroy(smooth);
    sunlit_material_destroy(rough);
    sunlit_material_destroy(base);
    sunlit_material_destroy(clear);
    sunlit_material_destroy(mix);
    sunlit_material_destroy(coat);
}

/* ---- scenes -------------------------------------------------------------------- */

static sunlit_environment *uniform_environment(float radiance)
{
    float rgb[8 * 4 * 3];
    for (int i = 0; i < 8 * 4 * 3; ++i)
        rgb[i] = radiance;
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create_from_buffer(8, 4, 3, 0, 0, rgb, &image));
    sunlit_environment *env = NULL;
    if (image)
        CHECK_OK(sunlit_environment_create(image, NULL, NULL, &env));
    sunlit_image_destroy(image);
    return env;
}

/* Orthographic, straight down from z = 10 over (x0, y0), `size` across. */
static sunlit_camera_params top_camera(double x0, double y0, double size)
{
    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera);
    camera.type = SUNLIT_CAMERA_ORTHOGRAPHIC;
    memcpy(camera.camera_to_world, parts_identity, sizeof parts_identity);
    camera.camera_to_world[3] = x0;
    camera.camera_to_world[7] = y0;
    camera.camera_to_world[11] = 10.0;
    camera.ortho_scale = size;
    return camera;
}

enum { W = 32, H = 32, PIXELS = W * H };

typedef struct frame {
    float combined[PIXELS * 4];
    float variance[PIXELS * 3];
    sunlit_render_stats stats;
} frame;

static sunlit_render_params params_of(int samples, int max_bounces)
{
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = W;
    p.height = H;
    p.samples = samples;
    p.max_bounces = max_bounces;
    p.filter_width_px = 0.01; /* pixel centres: every sample sees the same surface */
    p.seed = 3;
    return p;
}

static void render(sunlit_scene *scene, const sunlit_camera_params *camera,
                   const sunlit_render_params *p, frame *out)
{
    memset(out, 0, sizeof *out);
    sunlit_render *r = NULL;
    CHECK_OK(sunlit_render_create(scene, camera, p, &r));
    if (!r)
        return;
    CHECK_OK(sunlit_render_run(r));
    CHECK_OK(sunlit_render_read_pass(r, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_pass(r, SUNLIT_PASS_VARIANCE, out->variance, 3, 0, 0));
    sunlit_render_stats_init(&out->stats);
    CHECK_OK(sunlit_render_get_stats(r, &out->stats));
    sunlit_render_destroy(r);
}

/* ---- clamping ------------------------------------------------------------------ */

static void test_clamp_direct(void)
{
    /* A Lambert plane of albedo 0.5 under a delta sun of irradiance 10 from
     * 30 degrees: every pixel 0.5 x 10 cos 30 / pi = 1.378. */
    const double lit = 0.5 * 10.0 * cos(30.0 * PI / 180.0) / PI;
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    if (!scene)
        return;
    sunlit_material *m = parts_lambert(0.5);
    int index;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    const float plane[12] = {-5, -5, 0, 5, -5, 0, 5, 5, 0, -5, 5, 0};
    parts_add_quad(scene, plane, 0);
    parts_add_sun(scene, 30.0, 10.0, 0.0);
    CHECK_OK(sunlit_scene_commit(scene));
    sunlit_camera_params camera = top_camera(0.0, 0.0, 2.0);
    frame *plain = malloc(sizeof *plain), *direct = malloc(sizeof *direct);
    frame *indirect = malloc(sizeof *indirect);
    if (plain && direct && indirect) {
        sunlit_render_params p = params_of(4, 0);
        render(scene, &camera, &p, plain);
        p.clamp_direct = 1.0;
        render(scene, &camera, &p, direct);
        p.clamp_direct = 0.0;
        p.clamp_indirect = 1.0;
        render(scene, &camera, &p, indirect);
        int unclamped_right = 1, clamped = 1;
        for (int i = 0; i < PIXELS; ++i)
            for (int c = 0; c < 3; ++c) {
                unclamped_right &= fabs(plain->combined[4 * i + c] - lit) < 1e-5 * lit;
                clamped &= fabsf(direct->combined[4 * i + c] - 1.0f) < 1e-6f;
            }
        printf("clamp direct: the plane %.4f unclamped (expected %.4f), %.6f at Clamp Direct "
               "1\n",
               plain->combined[0], lit, direct->combined[0]);
        CHECK(unclamped_right);
        CHECK(clamped);
        CHECK(memcmp(plain->combined, indirect->combined, sizeof plain->combined) == 0);
    }

    /* The background the camera sees is direct (Cycles' bounce - 1 < 0). */
    CHECK_OK(sunlit_scene_remove_instance(scene, 0));
    sunlit_environment *env = uniform_environment(5.0f);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
    CHECK_OK(sunlit_scene_commit(scene));
    if (plain && direct && indirect) {
        sunlit_render_params p = params_of(2, 0);
        p.clamp_direct = 2.0;
        render(scene, &camera, &p, direct);
        p.clamp_direct = 0.0;
        p.clamp_indirect = 2.0;
        render(scene, &camera, &p, indirect);
        int sky_clamped = 1, sky_kept = 1;
        for (int i = 0; i < PIXELS; ++i) {
            sky_clamped &= fabsf(direct->combined[4 * i] - 2.0f) < 1e-6f;
            sky_kept &= fabsf(indirect->combined[4 * i] - 5.0f) < 1e-5f;
        }
        CHECK(sky_clamped);
        CHECK(sky_kept);
    }
    free(plain);
    free(direct);
    free(indirect);
    sunlit_scene_destroy(scene);
}

static void test_clamp_indirect(void)
{
    /* An open box of albedo 0.9 (a floor and four walls) under a uniform
     * sky of 1, seen from above: light at every depth. */
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    if (!scene)
        return;
    sunlit_material *m = parts_lambert(0.9);
    int index;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    const float floor_[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const float wall_a[12] = {-1, -1, 0, -1, 1, 0, -1, 1, 2, -1, -1, 2};
    const float wall_b[12] = {1, -1, 0, 1, -1, 2, 1, 1, 2, 1, 1, 0};
    const float wall_c[12] = {-1, -1, 0, -1, -1, 2, 1, -1, 2, 1, -1, 0};
    const float wall_d[12] = {-1, 1, 0, 1, 1, 0, 1, 1, 2, -1, 1, 2};
    parts_add_quad(scene, floor_, 0);
    parts_add_quad(scene, wall_a, 0);
    parts_add_quad(scene, wall_b, 0);
    parts_add_quad(scene, wall_c, 0);
    parts_add_quad(scene, wall_d, 0);
    sunlit_environment *env = uniform_environment(1.0f);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
    CHECK_OK(sunlit_scene_commit(scene));
    sunlit_camera_params camera = top_camera(0.0, 0.0, 1.8);
    frame *plain = malloc(sizeof *plain), *clamped = malloc(sizeof *clamped);
    if (plain && clamped) {
        sunlit_render_params p = params_of(16, 6);
        p.rr_start_bounce = 100; /* no roulette: every depth's terms as they are */
        render(scene, &camera, &p, plain);
        p.clamp_indirect = 1e-3;
        render(scene, &camera, &p, clamped);
        const double *a = plain->stats.energy_by_depth, *b = clamped->stats.energy_by_depth;
        double indirect_plain = 0.0, indirect_clamped = 0.0;
        for (int d = 2; d < SUNLIT_RENDER_MAX_DEPTHS; ++d) {
            indirect_plain += a[d];
            indirect_clamped += b[d];
        }
        /* Each indirect term is at most 3e-3 in |R| + |G| + |B|, so its
         * luminance (weights summing to 1) at most 3e-3; a path of 6
         * bounces brings at most 3 terms (map, BSDF) a depth. */
        double bound = 3e-3 * 3.0 * (SUNLIT_RENDER_MAX_DEPTHS - 2);
        printf("clamp indirect: depth 0 %.6g / %.6g, depth 1 %.6g / %.6g, depths 2+ %.6g "
               "unclamped, %.6g at Clamp Indirect 1e-3\n",
               a[0], b[0], a[1], b[1], indirect_plain, indirect_clamped);
        CHECK(a[0] == b[0] && a[1] == b[1] && a[1] > 0.0);
        CHECK(indirect_plain > 0.1 * a[1]);
        CHECK(indirect_clamped < 0.05 * indirect_plain);
        CHECK(indirect_clamped <= bound * (double)plain->stats.camera_rays);
    }
    free(plain);
    free(clamped);
    sunlit_scene_destroy(scene);
}

/* ---- caustics and Filter Glossy ---------------------------------------------------- */

enum { GROUND = 0, MIRROR = 1, GLASS = 2, BLACK = 3 };

/* A ground of albedo 0.5, a vertical smooth mirror wall facing -y at
 * y = 0.5 and (with_glass) a sheet of rough glass (GGX alpha 0.2, one
 * interface, facing up) at z = 0.6 over x > 0.1, y < -0.1, under a sun of
 * irradiance 5 from 40 degrees towards -y, `angle_deg` across: the mirror
 * throws the sun onto the ground in front of it (found by BSDF sampling
 * alone), the glass bends it below (found by next-event estimation at the
 * glass). `black` makes both black Lambert. */
static sunlit_scene *caustic_scene(double angle_deg, int black, int with_glass)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    if (!scene)
        return NULL;
    sunlit_material *materials[4] = {parts_lambert(0.5), mirror(0.0), glass(0.2),
                                     parts_lambert(0.0)};
    for (int k = 0; k < 4; ++k) {
        int index;
        CHECK_OK(sunlit_scene_add_material(scene, materials[k], &index));
        sunlit_material_destroy(materials[k]);
    }
    const float ground[12] = {-6, -6, 0, 6, -6, 0, 6, 6, 0, -6, 6, 0};
    const float wall[12] = {-1.5f, 0.5f, 0, -1.5f, 0.5f, 1.2f, 0, 0.5f, 1.2f, 0, 0.5f, 0};
    const float sheet[12] = {0.1f, -1.5f, 0.6f, 1.5f, -1.5f, 0.6f, 1.5f, -0.1f, 0.6f,
                             0.1f, -0.1f, 0.6f};
    parts_add_quad(scene, ground, GROUND);
    parts_add_quad(scene, wall, black ? BLACK : MIRROR);
    if (with_glass)
        parts_add_quad(scene, sheet, black ? BLACK : GLASS);
    parts_add_sun(scene, 40.0, 5.0, angle_deg);
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static double box_sum(const float *pass, int channels, int channel)
{
    double s = 0.0;
    for (int i = 0; i < PIXELS; ++i)
        s += pass[channels * i + channel];
    return s;
}

static void test_caustics(void)
{
    sunlit_scene *scene = caustic_scene(2.0, 0, 1), *black = caustic_scene(2.0, 1, 1);
    frame *on = malloc(sizeof *on), *off = malloc(sizeof *off);
    frame *dark = malloc(sizeof *dark), *reflective = malloc(sizeof *reflective);
    if (scene && black && on && off && dark && reflective) {
        /* The whole scene from above: the ground everywhere (the walls are
         * seen edge-on or through, so compare the ground alone). */
        sunlit_camera_params camera = top_camera(0.0, -0.5, 3.2);
        sunlit_render_params p = params_of(16, 3);
        p.sampler = SUNLIT_SAMPLER_INDEPENDENT;
        render(scene, &camera, &p, on);
        render(black, &camera, &p, dark);
        p.caustics_reflective = 0;
        p.caustics_refractive = 0;
        render(scene, &camera, &p, off);
        p.caustics_reflective = 1;
        render(scene, &camera, &p, reflective);
        /* Pixels whose camera ray meets the ground first: left of the
         * glass sheet (x < 0.1) and in front of the wall (y < 0.5). */
        int ground_same = 1, compared = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                double wx = (x + 0.5) / W * 3.2 - 1.6, wy = 1.1 - (y + 0.5) / H * 3.2;
                if (wx > 0.05 || wy > 0.45)
                    continue;
                int i = y * W + x;
                ++compared;
                ground_same &= memcmp(off->combined + 4 * i, dark->combined + 4 * i,
                                      4 * sizeof(float)) == 0;
            }
        double sum_on = box_sum(on->combined, 4, 1), sum_off = box_sum(off->combined, 4, 1);
        double sum_reflective = box_sum(reflective->combined, 4, 1);
        printf("caustics: %d ground pixels compared; image sum %.4g with caustics, %.4g "
               "without, %.4g reflective only\n",
               compared, sum_on, sum_off, sum_reflective);
        CHECK(compared > PIXELS / 4);
        CHECK(ground_same);
        CHECK(sum_on > 1.02 * sum_off);
        CHECK(sum_reflective > sum_off && sum_reflective < sum_on);
    }
    free(on);
    free(off);
    free(dark);
    free(reflective);
    sunlit_scene_destroy(scene);
    sunlit_scene_destroy(black);
}

static void test_filter_glossy(void)
{
    sunlit_scene *scene = caustic_scene(2.0, 0, 0), *black = caustic_scene(2.0, 1, 0);
    frame *plain = malloc(sizeof *plain), *filtered = malloc(sizeof *filtered);
    frame *dark = malloc(sizeof *dark);
    if (scene && black && plain && filtered && dark) {
        /* The ground around the mirror's caustic, wide enough to hold
         * most of the blurred lobe's light. */
        sunlit_camera_params camera = top_camera(-0.75, -0.5, 4.0);
        sunlit_render_params p = params_of(64, 2);
        render(scene, &camera, &p, plain);
        render(black, &camera, &p, dark);
        p.filter_glossy = 1.0;
        render(scene, &camera, &p, filtered);
        double sun = box_sum(dark->combined, 4, 1) / PIXELS;
        double caustic_plain = box_sum(plain->combined, 4, 1) / PIXELS - sun;
        double caustic_filtered = box_sum(filtered->combined, 4, 1) / PIXELS - sun;
        double noise_plain = box_sum(plain->variance, 3, 1) / PIXELS;
        double noise_filtered = box_sum(filtered->variance, 3, 1) / PIXELS;
        printf("filter glossy: the ground around the mirror, the walls' share of its light "
               "%.4f unfiltered, %.4f at Filter Glossy 1 (the rest %.4f); mean variance %.3g "
               "and %.3g (%.0fx less)\n",
               caustic_plain, caustic_filtered, sun, noise_plain, noise_filtered,
               noise_plain / noise_filtered);
        /* The blurred lobe sends part of the sun's reflection above the
         * horizon, as Cycles' does: less light, never more, and most of it. */
        CHECK(caustic_plain > 0.0);
        CHECK(caustic_filtered > 0.6 * caustic_plain && caustic_filtered < 1.05 * caustic_plain);
        CHECK(noise_filtered < 0.01 * noise_plain);

        /* Direct light only: the first surface is never blurred. */
        p = params_of(8, 0);
        render(scene, &camera, &p, plain);
        p.filter_glossy = 1.0;
        render(scene, &camera, &p, filtered);
        CHECK(memcmp(plain->combined, filtered->combined, sizeof plain->combined) == 0);
    }
    free(plain);
    free(filtered);
    free(dark);
    sunlit_scene_destroy(scene);
    sunlit_scene_destroy(black);
}

static void test_bad_values(void)
{
    sunlit_scene *scene = caustic_scene(0.0, 1, 0);
    if (!scene)
        return;
    sunlit_camera_params camera = top_camera(0.0, 0.0, 2.0);
    const struct {
        const char *field;
        int which;
        double value;
    } bad[] = {{"clamp_direct", 0, -1.0},    {"clamp_indirect", 1, NAN},
               {"filter_glossy", 2, INFINITY}, {"caustics_reflective", 3, 2.0},
               {"caustics_refractive", 4, -1.0}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; ++k) {
        sunlit_render_params p = params_of(1, 0);
        switch (bad[k].which) {
        case 0: p.clamp_direct = bad[k].value; break;
        case 1: p.clamp_indirect = bad[k].value; break;
        case 2: p.filter_glossy = bad[k].value; break;
        case 3: p.caustics_reflective = (int)bad[k].value; break;
        default: p.caustics_refractive = (int)bad[k].value; break;
        }
        sunlit_render *r = NULL;
        CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &r), SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(r == NULL && strstr(sunlit_last_error(), bad[k].field) != NULL);
    }
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_blur();
    test_clamp_direct();
    test_clamp_indirect();
    test_caustics();
    test_filter_glossy();
    test_bad_values();
    return check_report("test_light_path_controls");
}
