/*
 * test_light_passes.c — the light passes (params.light_passes;
 * SUNLIT_PASS_DIFFUSE_DIRECT .. SUNLIT_PASS_ENVIRONMENT; film.h, "The
 * light passes") and what they rest on, the BSDF split by kind of lobe
 * (material.h, sunlit__material_eval_lobes, sunlit__bsdf_albedo_lobes and
 * the sample's lobe).
 *
 * The BSDF, over random direction pairs on both sides, for every kind of
 * node and composites of them:
 *   - the kinds sum to sunlit__material_eval (1e-6 relative);
 *   - a Lambert is diffuse only, a conductor glossy only, a dielectric
 *     glossy on wo's side and transmission on the other;
 *   - a sample's lobe is a kind that gives light along its direction
 *     (smooth samples), a refraction's is transmission;
 *   - the colours sum to the denoising albedo.
 * The render (render_scene.h: a grey ground and a cube under a sky with a
 * sun lamp; the cube half a red coated base, half rough glass, glowing):
 *   - on every pixel, sum over the kinds of (direct + indirect) x colour +
 *     emission + environment equals the combined pass (1e-5 relative);
 *   - the passes change nothing else: the combined pass is bit for bit the
 *     one rendered without them;
 *   - the ground alone: diffuse colour exactly its albedo, no glossy or
 *     transmission; the sky alone: environment = combined, nothing else;
 *   - the cube has glossy, transmission and emission light;
 *   - max_bounces 0: every indirect pass is 0, the sum still holds, and
 *     the ground's direct light is that of the render with bounces;
 *   - film_transparent: the environment pass keeps the sky the combined
 *     pass leaves out, and the other passes sum to combined;
 *   - the film's bytes: 396 a pixel more;
 *   - bad input: light_passes 2, a light pass read from a render without
 *     them.
 */
#include "check.h"
#include "render_scene.h"
#include "test_random.h"

#include "material/material.h"
#include "render/film.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 48, HEIGHT = 36, PIXELS = WIDTH * HEIGHT, SAMPLES = 32 };
enum { KINDS = SUNLIT__LOBE_KINDS, LIGHT_PASSES = 11 };

/* ---- the BSDF split ------------------------------------------------------- */

static sunlit_material *make(sunlit_material_params *p)
{
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(p, &m));
    return m;
}

static sunlit_material *lambert(double r, double g, double b)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.color_rgb[0] = r, p.color_rgb[1] = g, p.color_rgb[2] = b;
    return make(&p);
}

static sunlit_material *of_type(sunlit_material_type type, double roughness)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = type;
    p.roughness = roughness;
    p.tint_rgb[0] = 0.9, p.tint_rgb[1] = 0.7, p.tint_rgb[2] = 0.5;
    return make(&p);
}

static sunlit_material *pair(sunlit_material_type type, const sunlit_material *base,
                             const sunlit_material *second, double weight)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = type;
    p.base = base;
    p.second = second;
    p.mix_weight = weight;
    p.roughness = 0.1;
    return make(&p);
}

/* A coat (alpha 0.05) over base. */
static sunlit_material *coated(const sunlit_material *base)
{
    return pair(SUNLIT_MATERIAL_COAT, base, NULL, 0.5);
}

static void random_direction(uint64_t *rng, float w[3])
{
    float z = 2.0f * (float)test_next_uniform(rng) - 1.0f;
    float phi = 2.0f * 3.14159265f * (float)test_next_uniform(rng);
    float r = sqrtf(fmaxf(0.0f, 1.0f - z * z));
    w[0] = r * cosf(phi), w[1] = r * sinf(phi), w[2] = z;
}

/* Which kinds a node may give light to: bit k for kind k. glass: it holds
 * a dielectric, whose colours (its reflectance apart from its tinted
 * transmission) do not sum to its denoising albedo (its tint). */
static void check_split(const char *name, const sunlit_material *handle, unsigned kinds,
                        int glass)
{
    const sunlit__material *m = sunlit__material_node(handle);
    uint64_t rng = 0x51u + (uint64_t)strlen(name);
    int sums_differ = 0, foreign = 0, samples = 0, lobe_dark = 0, refraction_wrong = 0;
    int albedo_differ = 0;
    for (int n = 0; n < 4000; ++n) {
        float wo[3], wi[3], whole[3], lobes[KINDS][3];
        random_direction(&rng, wo);
        random_direction(&rng, wi);
        sunlit__material_eval(m, wo, wi, whole);
        sunlit__material_eval_lobes(m, wo, wi, lobes);
        for (int c = 0; c < 3; ++c) {
            float sum = 0.0f;
            for (int k = 0; k < KINDS; ++k) {
                sum += lobes[k][c];
                foreign += !(kinds & (1u << k)) && lobes[k][c] != 0.0f;
            }
            sums_differ += fabsf(sum - whole[c]) > 1e-6f * fabsf(whole[c]) + 1e-12f;
        }
        sunlit__bsdf_sample s;
        const float u0 = (float)test_next_uniform(&rng), u1 = (float)test_next_uniform(&rng);
        const float u2 = (float)test_next_uniform(&rng);
        sunlit__material_sample(m, wo, u0, u1, u2, &s);
        if (s.flags) {
            ++samples;
            foreign += !(kinds & (1u << s.lobe));
            refraction_wrong += ((s.flags & SUNLIT__BSDF_TRANSMISSION) != 0) !=
                                (s.lobe == SUNLIT__LOBE_TRANSMISSION);
            if (!(s.flags & SUNLIT__BSDF_DELTA)) {
                sunlit__material_eval_lobes(m, wo, s.wi, lobes);
                lobe_dark += !(fmaxf(lobes[s.lobe][0], fmaxf(lobes[s.lobe][1],
                                                              lobes[s.lobe][2])) > 0.0f);
            }
            float albedo[3], colours[KINDS][3];
            sunlit__bsdf_albedo(m, fabsf(wo[2]), &s, albedo);
            sunlit__bsdf_albedo_lobes(m, fabsf(wo[2]), &s, colours);
            for (int c = 0; c < 3; ++c) {
                float sum = colours[0][c] + colours[1][c] + colours[2][c];
                if (!glass)
                    albedo_differ += fabsf(sum - albedo[c]) > 1e-5f * albedo[c] + 1e-7f;
                for (int k = 0; k < KINDS; ++k)
                    foreign += !(kinds & (1u << k)) && colours[k][c] != 0.0f;
            }
        }
    }
    printf("%-22s samples %4d: sums differ %d, foreign kinds %d, dark lobes %d, "
           "refractions mislabelled %d, colours differ %d\n",
           name, samples, sums_differ, foreign, lobe_dark, refraction_wrong, albedo_differ);
    CHECK(samples > 0);
    CHECK(sums_differ == 0);
    CHECK(foreign == 0);
    CHECK(lobe_dark == 0);
    CHECK(refraction_wrong == 0);
    CHECK(albedo_differ == 0);
}

static void bsdf_split(void)
{
    enum { D = 1u, G = 2u, T = 4u };
    sunlit_material *red = lambert(0.7, 0.2, 0.1);
    sunlit_material *metal = of_type(SUNLIT_MATERIAL_CONDUCTOR, 0.3);
    sunlit_material *glass = of_type(SUNLIT_MATERIAL_DIELECTRIC, 0.2);
    sunlit_material *thin = of_type(SUNLIT_MATERIAL_THIN_GLASS, 0.0);
    sunlit_material *disney = of_type(SUNLIT_MATERIAL_DISNEY_DIFFUSE, 0.5);
    sunlit_material *sheen = of_type(SUNLIT_MATERIAL_SHEEN_3X, 0.5);
    sunlit_material *paint = red ? coated(red) : NULL;
    sunlit_material *mixed = paint && glass ? pair(SUNLIT_MATERIAL_MIX, paint, glass, 0.4)
                                            : NULL;
    sunlit_material *cloth = disney && sheen ? pair(SUNLIT_MATERIAL_ADD, disney, sheen, 0.8)
                                             : NULL;
    sunlit_material *plastic = red && metal ? pair(SUNLIT_MATERIAL_MIX, red, metal, 0.3) : NULL;
    if (red && metal && glass && thin && paint && mixed && cloth && plastic) {
        check_split("lambert", red, D, 0);
        check_split("rough conductor", metal, G, 0);
        check_split("rough dielectric", glass, G | T, 1);
        check_split("thin glass", thin, G | T, 1);
        check_split("coat over lambert", paint, D | G, 0);
        check_split("mix coat / glass", mixed, D | G | T, 1);
        check_split("disney + 3.x sheen", cloth, D, 0);
        check_split("mix lambert / metal", plastic, D | G, 0);
    }
    sunlit_material *all[] = {red, metal, glass, thin, disney, sheen, paint, mixed, cloth,
                              plastic};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i)
        sunlit_material_destroy(all[i]);
}

/* ---- the render ------------------------------------------------------------ */

typedef struct frame {
    float combined[PIXELS * 4];
    float light[LIGHT_PASSES][PIXELS * 3];
    size_t film_bytes;
} frame;

/* The scene: the cube half a red coated base, half rough glass, glowing
 * faintly; a sun lamp 40 degrees from the zenith besides the sky. */
static sunlit_scene *build(void)
{
    sunlit_material *red = lambert(0.7, 0.2, 0.1);
    sunlit_material *paint = red ? coated(red) : NULL;
    sunlit_material *glass = of_type(SUNLIT_MATERIAL_DIELECTRIC, 0.15);
    sunlit_material *cube = NULL;
    if (paint && glass) {
        sunlit_material_params p;
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_MIX;
        p.base = paint;
        p.second = glass;
        p.mix_weight = 0.5;
        p.emission_rgb[0] = 0.3, p.emission_rgb[1] = 0.2, p.emission_rgb[2] = 0.1;
        cube = make(&p);
    }
    sunlit_scene *scene = NULL;
    if (cube)
        CHECK_OK(render_scene_create_with(NULL, cube, &scene));
    sunlit_material_destroy(red);
    sunlit_material_destroy(paint);
    sunlit_material_destroy(glass);
    sunlit_material_destroy(cube);
    if (!scene)
        return NULL;
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_SUN;
    lamp.power = 3.0;
    const double t = 40.0 * RENDER_SCENE_PI / 180.0;
    const double rotation[16] = {1, 0, 0, 0, 0, cos(t), -sin(t), 0,
                                 0, sin(t), cos(t), 0, 0, 0, 0, 1};
    memcpy(lamp.lamp_to_world, rotation, sizeof rotation);
    int sun;
    CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &sun));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void render(sunlit_scene *scene, int light_passes, int max_bounces, int transparent,
                   frame *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 11);
    p.light_passes = light_passes;
    p.max_bounces = max_bounces;
    p.film_transparent = transparent;
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (!render)
        return;
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    for (int k = 0; k < LIGHT_PASSES; ++k) {
        sunlit_pass pass = (sunlit_pass)(SUNLIT_PASS_DIFFUSE_DIRECT + k);
        if (light_passes) {
            CHECK_OK(sunlit_render_read_pass(render, pass, out->light[k], 3, 0, 0));
        } else {
            CHECK_STATUS(sunlit_render_read_pass(render, pass, out->light[k], 3, 0, 0),
                         SUNLIT_ERROR_INVALID_ARGUMENT);
            CHECK(strstr(sunlit_last_error(), "params.light_passes") != NULL);
        }
    }
    out->film_bytes = render_scene_film_bytes(render);
    sunlit_render_destroy(render);
}

/* Pixels where the passes do not add up to the combined pass (with the
 * environment, or without it for a transparent film). */
static int sum_mismatches(const frame *f, int with_environment)
{
    int differ = 0;
    for (int i = 0; i < PIXELS; ++i)
        for (int c = 0; c < 3; ++c) {
            double sum = f->light[SUNLIT__LIGHT_SLOT_EMISSION][3 * i + c];
            if (with_environment)
                sum += f->light[SUNLIT__LIGHT_SLOT_ENVIRONMENT][3 * i + c];
            for (int kind = 0; kind < KINDS; ++kind)
                sum += ((double)f->light[3 * kind][3 * i + c] +
                        f->light[3 * kind + 1][3 * i + c]) *
                       f->light[3 * kind + 2][3 * i + c];
            double want = f->combined[4 * i + c];
            differ += fabs(sum - want) > 1e-5 * fabs(want) + 1e-7;
        }
    return differ;
}

static double pass_total(const frame *f, int slot)
{
    double sum = 0.0;
    for (int i = 0; i < 3 * PIXELS; ++i)
        sum += f->light[slot][i];
    return sum;
}

static void render_passes(void)
{
    frame *with = malloc(sizeof *with), *without = malloc(sizeof *without);
    frame *direct = malloc(sizeof *direct), *clear = malloc(sizeof *clear);
    sunlit_scene *scene = with && without && direct && clear ? build() : NULL;
    CHECK(scene != NULL);
    if (scene) {
        render(scene, 1, 3, 0, with);
        render(scene, 0, 3, 0, without);
        int sums = sum_mismatches(with, 1);
        printf("light passes: %d channel values of %d do not add up to combined\n", sums,
               3 * PIXELS);
        CHECK(sums == 0);
        CHECK(memcmp(with->combined, without->combined, sizeof with->combined) == 0);
        CHECK(with->film_bytes == without->film_bytes + (size_t)PIXELS * 396u);

        /* The ground (a bottom corner) and the sky (the top row's middle). */
        int ground = (HEIGHT - 2) * WIDTH + 2, sky = WIDTH / 2;
        for (int c = 0; c < 3; ++c) {
            CHECK(with->light[2][3 * ground + c] == 0.5f);
            CHECK(with->light[5][3 * ground + c] == 0.0f);
            CHECK(with->light[8][3 * ground + c] == 0.0f);
            CHECK(with->light[SUNLIT__LIGHT_SLOT_EMISSION][3 * ground + c] == 0.0f);
            CHECK(with->light[0][3 * ground + c] > 0.0f);
            CHECK(with->combined[4 * sky + 3] == 1.0f); /* an opaque film's sky */
            /* The passes add up in float, the combined pass in double. */
            CHECK(fabsf(with->light[SUNLIT__LIGHT_SLOT_ENVIRONMENT][3 * sky + c] -
                        with->combined[4 * sky + c]) <= 1e-6f * with->combined[4 * sky + c]);
            for (int k = 0; k < SUNLIT__LIGHT_SLOT_ENVIRONMENT; ++k)
                CHECK(with->light[k][3 * sky + c] == 0.0f);
        }
        double glossy = pass_total(with, 3) + pass_total(with, 4);
        double transmission = pass_total(with, 6) + pass_total(with, 7);
        double emission = pass_total(with, SUNLIT__LIGHT_SLOT_EMISSION);
        printf("light passes: glossy %.3f, transmission %.3f, emission %.3f, "
               "diffuse indirect %.3f (sums over the frame)\n",
               glossy, transmission, emission, pass_total(with, 1));
        CHECK(glossy > 0.0 && transmission > 0.0 && emission > 0.0);
        CHECK(pass_total(with, 1) > 0.0);

        render(scene, 1, 0, 0, direct);
        CHECK(sum_mismatches(direct, 1) == 0);
        /* One scattering draws the same numbers whatever the bounces
         * after it: the ground's direct light is the same. */
        for (int c = 0; c < 3; ++c) {
            float d3 = with->light[0][3 * ground + c], d0 = direct->light[0][3 * ground + c];
            CHECK(d0 > 0.0f && fabsf(d3 - d0) <= 1e-6f * d0);
        }
        CHECK(pass_total(direct, 1) == 0.0 && pass_total(direct, 4) == 0.0 &&
              pass_total(direct, 7) == 0.0);

        render(scene, 1, 3, 1, clear);
        CHECK(sum_mismatches(clear, 0) == 0);
        CHECK(clear->combined[4 * sky] == 0.0f && clear->combined[4 * sky + 3] == 0.0f);
        CHECK(memcmp(clear->light[SUNLIT__LIGHT_SLOT_ENVIRONMENT],
                     with->light[SUNLIT__LIGHT_SLOT_ENVIRONMENT],
                     sizeof with->light[0]) == 0);

        sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 11);
        p.light_passes = 2;
        sunlit_camera_params camera;
        render_scene_camera(&camera);
        sunlit_render *bad = NULL;
        CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &bad),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "light_passes 2") != NULL);
    }
    sunlit_scene_destroy(scene);
    free(with);
    free(without);
    free(direct);
    free(clear);
}

int main(void)
{
    bsdf_split();
    render_passes();
    return check_report("test_light_passes");
}
