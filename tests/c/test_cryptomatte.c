/*
 * test_cryptomatte.c — Cryptomatte coverage (params.cryptomatte_ranks;
 * sunlit_render_read_cryptomatte) on the render tests' scene
 * (render_scene.h: the ground, instance 0 of material 0, and the cube,
 * instance 1 of material 1, under a sky):
 *   - on every pixel the coverages add up to the combined pass's alpha
 *     (every sample that hits geometry counts once, for its first surface),
 *     and are ranked, the largest first, with (-1, 0) past the ids met;
 *   - inside the cube's image its id alone, coverage 1; on the open ground
 *     the ground's; the sky no id; the cube's outline both, each partly;
 *   - the material ids follow the instances' (one material each);
 *   - a single rank keeps the first id a pixel met, with the coverage the
 *     four ranks give that id;
 *   - the film's bytes: 16 a pixel a rank;
 *   - bad input: ranks 17, a render without coverage, a kind that is not a
 *     sunlit_id_kind, a read while the render runs.
 */
#include "check.h"
#include "render_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 48, HEIGHT = 36, PIXELS = WIDTH * HEIGHT, SAMPLES = 32, RANKS = 4 };

typedef struct coverage {
    int32_t ids[PIXELS * RANKS];
    float share[PIXELS * RANKS];
    int32_t material_ids[PIXELS * RANKS];
    float material_share[PIXELS * RANKS];
    float combined[PIXELS * 4];
    size_t film_bytes;
} coverage;

static void render(sunlit_scene *scene, int ranks, coverage *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 3);
    p.cryptomatte_ranks = ranks;
    p.film_transparent = 1; /* so that alpha is the coverage the ranks share */
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (!render)
        return;
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_cryptomatte(render, SUNLIT_ID_INSTANCE, out->ids, out->share,
                                            0));
    CHECK_OK(sunlit_render_read_cryptomatte(render, SUNLIT_ID_MATERIAL, out->material_ids,
                                            out->material_share, 0));
    out->film_bytes = render_scene_film_bytes(render);
    CHECK_STATUS(sunlit_render_read_cryptomatte(render, (sunlit_id_kind)2, out->ids, out->share,
                                                0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "kind 2") != NULL);
    sunlit_render_destroy(render);
}

int main(void)
{
    coverage *four = malloc(sizeof *four), *one = malloc(sizeof *one);
    coverage *none = malloc(sizeof *none);
    sunlit_scene *scene = NULL;
    CHECK(four && one && none);
    if (four && one && none)
        CHECK_OK(render_scene_create(NULL, &scene));
    if (scene) {
        render(scene, RANKS, four);
        int sums = 0, ranked = 0, tails = 0, cube_only = 0, ground_only = 0, sky = 0, edges = 0;
        int materials = 0;
        for (int i = 0; i < PIXELS; ++i) {
            const int32_t *id = four->ids + RANKS * i;
            const float *share = four->share + RANKS * i;
            double sum = 0.0;
            for (int k = 0; k < RANKS; ++k) {
                sum += share[k];
                ranked += k > 0 && share[k] > share[k - 1];
                tails += id[k] < 0 && share[k] != 0.0f;
                materials += id[k] != four->material_ids[RANKS * i + k] ||
                             share[k] != four->material_share[RANKS * i + k];
            }
            sums += fabs(sum - four->combined[4 * i + 3]) > 1e-6;
            cube_only += id[0] == 1 && share[0] == 1.0f;
            ground_only += id[0] == 0 && share[0] == 1.0f;
            sky += id[0] == -1;
            edges += id[0] >= 0 && id[1] >= 0 && id[0] != id[1] && share[1] > 0.0f;
        }
        printf("cryptomatte: %d pixels the cube's alone, %d the ground's, %d sky, %d on an "
               "outline\n",
               cube_only, ground_only, sky, edges);
        CHECK(sums == 0);
        CHECK(ranked == 0 && tails == 0);
        CHECK(materials == 0);
        CHECK(cube_only > 20 && ground_only > 200 && sky > 20 && edges > 10);
        CHECK(four->film_bytes == (size_t)PIXELS * (213u + 16u * RANKS));

        render(scene, 1, one);
        int kept = 0, first = 0;
        for (int i = 0; i < PIXELS; ++i) {
            if (one->ids[i] < 0)
                continue;
            ++first;
            for (int k = 0; k < RANKS; ++k)
                kept += four->ids[RANKS * i + k] == one->ids[i] &&
                        four->share[RANKS * i + k] == one->share[i];
        }
        CHECK(first > 0 && kept == first);

        sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 3);
        p.cryptomatte_ranks = SUNLIT_MAX_CRYPTOMATTE_RANKS + 1;
        sunlit_camera_params camera;
        render_scene_camera(&camera);
        sunlit_render *bad = NULL;
        CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &bad),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "cryptomatte_ranks 17") != NULL);

        p.cryptomatte_ranks = 0;
        sunlit_render *plain = NULL;
        CHECK_OK(render_scene_run(scene, &p, &plain));
        if (plain) {
            CHECK_STATUS(sunlit_render_read_cryptomatte(plain, SUNLIT_ID_INSTANCE, none->ids,
                                                        none->share, 0),
                         SUNLIT_ERROR_INVALID_ARGUMENT);
            CHECK(strstr(sunlit_last_error(), "params.cryptomatte_ranks") != NULL);
            sunlit_render_destroy(plain);
        }

        /* While it runs the read is refused; once it has ended it reads. */
        p.cryptomatte_ranks = RANKS;
        p.samples = 4096;
        sunlit_render *running = NULL;
        CHECK_OK(sunlit_render_create(scene, &camera, &p, &running));
        if (running) {
            CHECK_OK(sunlit_render_start(running));
            sunlit_status during = sunlit_render_read_cryptomatte(
                running, SUNLIT_ID_INSTANCE, none->ids, none->share, 0);
            CHECK(during == SUNLIT_ERROR_INVALID_ARGUMENT);
            CHECK(strstr(sunlit_last_error(), "running") != NULL);
            CHECK_OK(sunlit_render_cancel(running));
            sunlit_render_wait(running);
            CHECK_OK(sunlit_render_read_cryptomatte(running, SUNLIT_ID_INSTANCE, none->ids,
                                                    none->share, 0));
            sunlit_render_destroy(running);
        }
    }
    sunlit_scene_destroy(scene);
    free(four);
    free(one);
    free(none);
    return check_report("test_cryptomatte");
}
