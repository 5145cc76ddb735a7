/*
 * cmd_probe.c — `sunlit probe FILE -o OUT.png`: renders the probe scene
 * (probe_scene.h: a grey, a chrome and a car-paint sphere on a ground) under
 * a panorama, as it is (off), with its bright sources extracted as parallel
 * lights (extract), and with the sun corrected as `correct` corrects it
 * (compensate, reconstruct), to see what extraction and correction do
 * without Blender. --compare puts the modes side by side in one labelled
 * strip.
 */
#include "commands.h"
#include "correct_options.h"
#include "map_report.h"
#include "probe_picture.h"
#include "probe_scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef enum probe_mode { MODE_OFF, MODE_EXTRACT, MODE_COMPENSATE, MODE_RECONSTRUCT } probe_mode;

static const char *const mode_names[] = {"off", "extract", "compensate", "reconstruct"};
/* What each mode's panel is labelled with. */
static const char *const mode_labels[] = {"original", "extracted", "compensated",
                                          "reconstructed"};

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit probe FILE -o OUT.png [--exr OUT.exr]\n"
            "                    [--mode off|extract|compensate|reconstruct] [--compare]\n"
            "                    [--samples N | --noise-threshold X] [--width W] [options]\n\n"
            "Renders a grey (albedo 0.18), a chrome and a car-paint sphere on a grey\n"
            "ground under the panorama (docs/rendering.md, \"Probe\").\n"
            "  -o, --output OUT.png  the picture (sRGB; .png, .jpg or .tif), exposed so the\n"
            "                      grey sphere's lit side is mid grey\n"
            "  --exr OUT.exr       the same, linear (the panorama's units)\n"
            "  --mode M            off: the map as it is; extract (default): its sources as\n"
            "                      parallel lights and the residual; compensate: their sun\n"
            "                      scaled to the fitted sky's own ratio (or --ratio);\n"
            "                      reconstruct: to the model sun (needs correct's place,\n"
            "                      time and --sky-pixel); both keep the sources of a map\n"
            "                      that is not daylight with a sun as measured (warning\n"
            "                      not_daylight) unless --force is given\n"
            "  --compare           one strip: original, extracted, compensated (or\n"
            "                      reconstructed when its options are given), one\n"
            "                      exposure (the original's), each panel labelled\n"
            "  --samples N         samples per pixel, the most with --noise-threshold\n"
            "                      (default 64)\n"
            "  --noise-threshold X stop a pixel when its relative standard error is below X\n"
            "  --width W           pixels, 16..8192 (default 480); the height is W / 2\n"
            "  --threads N         0 (default): one per processor\n"
            "  --seed S            the random sequence, >= 0 (default 0)\n"
            "  --sampler K         sobol (default: Owen-scrambled Sobol, less noise per\n"
            "                      sample; --noise-threshold then stops pixels later than\n"
            "                      it needs to) or independent\n"
            "  --max-bounces N     0 (direct light only) .. 1024 (default 8)\n"
            "  --json              the report as one JSON object on stdout\n\n"
            "The correction (as `sunlit correct`):\n%s\n"
            "The place and time (reconstruct; --time alone dates the IES ratio):\n%s\n"
            "Detection:\n%s",
            correct_options_help, place_options_help, map_options_help);
}

typedef struct options {
    map_options map;
    correct_options correct;
    const char *input, *output_path, *exr_path;
    probe_mode mode;
    int have_mode, compare, json;
    int width, samples, threads, seed, max_bounces;
    int sampler; /* a sunlit_sampler */
    double noise_threshold;
    /* The first correction option given (they only act on a correction
     * panel), for refusing them in off and extract. */
    const char *correction_option;
} options;

static int parse_mode(const char *text, probe_mode *mode)
{
    for (int m = MODE_OFF; m <= MODE_RECONSTRUCT; ++m) {
        if (!strcmp(text, mode_names[m])) {
            *mode = (probe_mode)m;
            return 0;
        }
    }
    fprintf(stderr, "sunlit probe: --mode expects off, extract, compensate or reconstruct, "
                    "got '%s'\n",
            text);
    return -1;
}

static int parse_sampler(const char *text, int *sampler)
{
    if (!strcmp(text, "independent"))
        *sampler = SUNLIT_SAMPLER_INDEPENDENT;
    else if (!strcmp(text, "sobol"))
        *sampler = SUNLIT_SAMPLER_SOBOL;
    else {
        fprintf(stderr, "sunlit probe: --sampler expects independent or sobol, got '%s'\n",
                text);
        return -1;
    }
    return 0;
}

/* Whether a path names a file format `probe` writes as 8-bit sRGB. */
static int is_ldr_name(const char *path)
{
    const char *dot = strrchr(path, '.');
    static const char *const extensions[] = {".png", ".jpg", ".jpeg", ".tif", ".tiff"};
    for (size_t i = 0; dot && i < sizeof extensions / sizeof extensions[0]; ++i) {
        const char *a = dot, *b = extensions[i];
        while (*a && *b && (*a | 0x20) == *b)
            ++a, ++b;
        if (!*a && !*b)
            return 1;
    }
    return 0;
}

/* An output path given once: 0, or -1 (reported) when `option` repeats it. */
static int set_output(const char **slot, const char *option, const char *value)
{
    if (*slot) {
        fprintf(stderr, "sunlit probe: %s is given twice ('%s' and '%s'): give it once\n",
                option, *slot, value);
        return -1;
    }
    *slot = value;
    return 0;
}

/* 0 ok, 2 usage error (reported), -1: --help was printed. */
static int parse(options *o, int argc, char **argv)
{
    for (int i = 1; i < argc; ++i) {
        int first = i;
        int used = map_options_parse(&o->map, argc, argv, &i);
        if (used == 0) {
            used = correct_options_parse(&o->correct, "probe", argc, argv, &i);
            if (used > 0 && !o->correction_option)
                o->correction_option = argv[first];
        }
        if (used < 0)
            return 2;
        if (used)
            continue;
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help(stdout);
            return -1;
        }
        if (!strcmp(a, "--compare")) {
            o->compare = 1;
            continue;
        }
        if (!strcmp(a, "--json")) {
            o->json = 1;
            continue;
        }
        if (a[0] == '-' && a[1] != '\0') {
            static const char *const known[] = {"-o", "--output", "--exr", "--mode",
                                                "--samples", "--noise-threshold", "--width",
                                                "--threads", "--seed", "--max-bounces",
                                                "--sampler"};
            int is_known = 0;
            for (size_t k = 0; k < sizeof known / sizeof known[0]; ++k)
                is_known = is_known || !strcmp(a, known[k]);
            if (!is_known) {
                fprintf(stderr, "sunlit probe: unknown option '%s'\n", a);
                return 2;
            }
            const char *v = cli_option_value(argc, argv, &i);
            if (!v)
                return 2;
            int bad = 0;
            if (!strcmp(a, "-o") || !strcmp(a, "--output"))
                bad = set_output(&o->output_path, "-o", v);
            else if (!strcmp(a, "--exr"))
                bad = set_output(&o->exr_path, "--exr", v);
            else if (!strcmp(a, "--mode"))
                bad = parse_mode(v, &o->mode), o->have_mode = 1;
            else if (!strcmp(a, "--samples"))
                bad = cli_parse_int(a, v, &o->samples) ||
                      place_check_int("probe", a, o->samples, 1, 1 << 20, "samples per pixel");
            else if (!strcmp(a, "--noise-threshold"))
                bad = cli_parse_double(a, v, &o->noise_threshold) ||
                      place_check_double("probe", a, o->noise_threshold, 0.0, 1, 1.0, 0,
                                         "relative standard error");
            else if (!strcmp(a, "--width"))
                bad = cli_parse_int(a, v, &o->width) ||
                      place_check_int("probe", a, o->width, 16, 8192, "pixels");
            else if (!strcmp(a, "--threads"))
                bad = cli_parse_int(a, v, &o->threads) ||
                      place_check_int("probe", a, o->threads, 0, 1024, "threads");
            else if (!strcmp(a, "--sampler"))
                bad = parse_sampler(v, &o->sampler);
            else if (!strcmp(a, "--max-bounces"))
                bad = cli_parse_int(a, v, &o->max_bounces) ||
                      place_check_int("probe", a, o->max_bounces, 0, 1024, "bounces");
            else
                bad = cli_parse_int(a, v, &o->seed) ||
                      place_check_int("probe", a, o->seed, 0, 2147483647, "seed");
            if (bad)
                return 2;
            continue;
        }
        if (o->input) {
            fprintf(stderr, "sunlit probe: one input file at a time ('%s' and '%s')\n",
                    o->input, a);
            return 2;
        }
        o->input = a;
    }
    if (map_options_check(&o->map, "probe") || correct_options_check(&o->correct, "probe"))
        return 2;
    const char *problem = NULL;
    if (!o->input)
        problem = "FILE is required";
    else if (!o->output_path)
        problem = "-o OUT.png is required";
    else if (!is_ldr_name(o->output_path))
        problem = "-o names the sRGB picture: .png, .jpg or .tif (the linear one is --exr)";
    else if (o->compare && o->have_mode && o->mode != MODE_COMPENSATE &&
             o->mode != MODE_RECONSTRUCT)
        problem = "--compare renders off, extract and the correction: --mode may only pick "
                  "compensate or reconstruct for its last panel";
    if (problem) {
        fprintf(stderr, "sunlit probe: %s\n", problem);
        return 2;
    }
    if (!o->compare && o->correction_option &&
        (o->mode == MODE_OFF || o->mode == MODE_EXTRACT)) {
        fprintf(stderr,
                "sunlit probe: %s is a correction option, and --mode %s%s renders no "
                "correction (--mode compensate, reconstruct or --compare use it)\n",
                o->correction_option, mode_names[o->mode], o->have_mode ? "" : " (the default)");
        return 2;
    }
    /* Reconstruction: asked for, or the last panel of --compare when its
     * options are given. */
    if (o->compare && !o->have_mode)
        o->mode = correct_options_reconstruction_given(&o->correct) ? MODE_RECONSTRUCT
                                                                     : MODE_COMPENSATE;
    if (o->mode == MODE_RECONSTRUCT) {
        problem = correct_options_reconstruction_problem(
            &o->correct, o->have_mode ? "--mode reconstruct" : "--compare with reconstruction");
        if (problem) {
            fprintf(stderr, "sunlit probe: %s\n", problem);
            return 2;
        }
    }
    return 0;
}

/* One rendered panel and what the report says of it. */
typedef struct panel {
    probe_mode mode;
    float *rgba;       /* width x height x 4, the combined pass */
    double scale;      /* on the sources (1: none) */
    double nits_per_unit;
    int light_count, sun_light;
    double samples_mean;
    int samples_most;
    double elapsed_s, error_mean, error_p95;
    probe_grey_levels grey;
    /* Light terms too bright for the renderer's float, left out
     * (sunlit_render_stats.dropped_contributions): above 0 the panel is
     * darker than its light. */
    int64_t dropped_contributions;
    cJSON *correction; /* the correction's report (compensate, reconstruct) */
    /* A correction panel of --compare on a map with no detected source:
     * there is no sun to correct, so the panel shows the extracted render
     * and says why. */
    int not_applicable;
} panel;

/* Why a correction panel is not applicable (the library's words). */
static const char no_sun_reason[] = "no source was detected, so there is no sun to correct";

/* What every panel of a run shares: the map, its detection, and the scene
 * on its device (built once: the car paint bake is the slow part). */
typedef struct probe_run {
    const options *o;
    sunlit_image *map;
    sunlit_extraction *extraction;
    sunlit_device *device;
    sunlit_scene *scene;
    int width, height;
    int paint_nodes[3];
} probe_run;

static int fail(sunlit_status status)
{
    cli_report_failure("probe", status);
    return 1;
}

/* The correction of `mode` on the run's map: *scale and *nits, and its
 * report in p->correction. 0 or 1 (reported). */
static int correct(probe_run *run, panel *p)
{
    options *o = (options *)run->o;
    p->scale = 1.0;
    p->nits_per_unit = sunlit_image_nits_per_unit(run->map, NULL);
    if (p->mode == MODE_COMPENSATE) {
        p->correction = correct_run_compensation(&o->correct, "probe", o->input, run->map,
                                                 run->extraction, &p->scale);
    } else if (p->mode == MODE_RECONSTRUCT) {
        p->correction = correct_run_reconstruction(&o->correct, "probe", o->input, run->map,
                                                   run->extraction, &p->scale,
                                                   &p->nits_per_unit);
    } else {
        return 0;
    }
    return p->correction ? 0 : 1;
}

static int render_panel(probe_run *run, panel *p)
{
    const options *o = run->o;
    if (correct(run, p))
        return 1;
    sunlit_environment_params env_params;
    sunlit_environment_params_init(&env_params);
    env_params.use_extraction = p->mode != MODE_OFF;
    env_params.source_scale = p->scale;
    sunlit_environment *environment = NULL;
    sunlit_status status = sunlit_environment_create(
        run->map, p->mode == MODE_OFF ? NULL : run->extraction, &env_params, &environment);
    if (status != SUNLIT_OK)
        return fail(status);
    sunlit_environment_info env_info;
    sunlit_environment_info_init(&env_info);
    status = sunlit_environment_get_info(environment, &env_info);
    p->light_count = status == SUNLIT_OK ? env_info.light_count : 0;
    p->sun_light = 0;
    for (int i = 0; i < p->light_count; ++i) {
        sunlit_environment_light light;
        sunlit_environment_light_init(&light);
        if (sunlit_environment_get_light(environment, i, &light) == SUNLIT_OK && light.is_sun)
            p->sun_light = 1;
    }
    if (status == SUNLIT_OK)
        status = sunlit_scene_set_environment(run->scene, environment);
    sunlit_environment_destroy(environment); /* the scene retained it */
    if (status == SUNLIT_OK)
        status = sunlit_scene_commit(run->scene);
    if (status != SUNLIT_OK)
        return fail(status);

    sunlit_camera_params camera;
    probe_camera(run->width, run->height, &camera);
    sunlit_render_params params;
    sunlit_render_params_init(&params);
    params.width = run->width;
    params.height = run->height;
    params.samples = o->samples;
    params.noise_threshold = o->noise_threshold;
    params.seed = (uint64_t)o->seed;
    params.max_bounces = o->max_bounces;
    params.sampler = o->sampler;
    sunlit_render *render = NULL;
    status = sunlit_render_create(run->scene, &camera, &params, &render);
    if (status == SUNLIT_OK)
        status = sunlit_render_run(render);
    size_t pixels = (size_t)run->width * (size_t)run->height;
    p->rgba = malloc(pixels * 4 * sizeof(float));
    float *albedo = malloc(pixels * 3 * sizeof(float));
    float *normal = malloc(pixels * 3 * sizeof(float));
    float *count = malloc(pixels * sizeof(float));
    float *variance = malloc(pixels * 3 * sizeof(float));
    if (status == SUNLIT_OK && (!p->rgba || !albedo || !normal || !count || !variance)) {
        fprintf(stderr, "sunlit probe: out of memory\n");
        status = SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    if (status == SUNLIT_OK)
        status = sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, p->rgba, 4, 0, 0);
    if (status == SUNLIT_OK)
        status = sunlit_render_read_pass(render, SUNLIT_PASS_ALBEDO, albedo, 3, 0, 0);
    if (status == SUNLIT_OK)
        status = sunlit_render_read_pass(render, SUNLIT_PASS_NORMAL, normal, 3, 0, 0);
    if (status == SUNLIT_OK)
        status = sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0);
    if (status == SUNLIT_OK)
        status = sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, variance, 3, 0, 0);
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    if (status == SUNLIT_OK)
        status = sunlit_render_get_progress(render, &progress);
    sunlit_render_stats stats;
    sunlit_render_stats_init(&stats);
    if (status == SUNLIT_OK)
        status = sunlit_render_get_stats(render, &stats);
    if (status != SUNLIT_OK) {
        sunlit_render_destroy(render);
        free(albedo);
        free(normal);
        free(count);
        free(variance);
        if (status != SUNLIT_ERROR_OUT_OF_MEMORY)
            fail(status);
        return 1;
    }
    double total = 0.0;
    p->samples_most = 0;
    for (size_t i = 0; i < pixels; ++i) {
        total += count[i];
        if (count[i] > p->samples_most)
            p->samples_most = (int)count[i];
    }
    p->samples_mean = total / (double)pixels;
    p->elapsed_s = progress.elapsed_s;
    p->dropped_contributions = stats.dropped_contributions;
    p->error_mean = progress.relative_error_mean;
    p->error_p95 = progress.relative_error_p95;
    probe_grey_sphere_levels(run->width, run->height, p->rgba, 4, albedo, normal, variance,
                             &p->grey);
    sunlit_render_destroy(render);
    free(albedo);
    free(normal);
    free(count);
    free(variance);
    return 0;
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* The strip of all panels into the staged outputs: 0 or 1 (reported). */
static int write_pictures(const probe_run *run, cli_outputs *outputs, const panel *panels,
                          int count, double exposure)
{
    const options *o = run->o;
    int width = run->width * count, height = run->height;
    size_t values = (size_t)width * (size_t)height * 3;
    uint8_t *srgb = malloc(values);
    float *linear = o->exr_path ? malloc(values * sizeof(float)) : NULL;
    if (!srgb || (o->exr_path && !linear)) {
        free(srgb);
        free(linear);
        fprintf(stderr, "sunlit probe: out of memory\n");
        return 1;
    }
    for (int k = 0; k < count; ++k)
        probe_picture_place(panels[k].rgba, 4, run->width, run->height, k, count, exposure,
                            linear, srgb);
    if (o->compare) {
        for (int k = 0; k < count; ++k) {
            char label[256];
            if (panels[k].not_applicable)
                snprintf(label, sizeof label, "%s: no sun found", mode_labels[panels[k].mode]);
            else
                snprintf(label, sizeof label, "%s: %s", mode_labels[panels[k].mode],
                         base_name(o->input));
            sunlit_status status =
                probe_picture_label(srgb, run->width, run->height, k, count, label);
            if (status != SUNLIT_OK) {
                /* A missing font costs the labels, not the picture. */
                fprintf(stderr, "sunlit probe: the labels are left out: %s\n",
                        cli_error_message(status));
                break;
            }
        }
    }
    sunlit_status status =
        sunlit_image_write_ldr(cli_outputs_staging(outputs, o->output_path), width, height, srgb);
    free(srgb);
    if (status != SUNLIT_OK) {
        free(linear);
        cli_outputs_report_failure(outputs, o->output_path, status);
        return 1;
    }
    if (linear) {
        sunlit_image *image = NULL;
        status = sunlit_image_create(width, height, linear, &image);
        free(linear);
        if (status == SUNLIT_OK)
            status = sunlit_image_set_nits_per_unit(image, panels[count - 1].nits_per_unit);
        if (status == SUNLIT_OK)
            status = sunlit_image_write_exr(image, cli_outputs_staging(outputs, o->exr_path));
        sunlit_image_destroy(image);
        if (status != SUNLIT_OK) {
            cli_outputs_report_failure(outputs, o->exr_path, status);
            return 1;
        }
    }
    return 0;
}

static cJSON *report_json(const probe_run *run, const panel *panels, int count, double exposure)
{
    const options *o = run->o;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "file", o->input);
    cJSON_AddStringToObject(j, "output", o->output_path);
    if (o->exr_path)
        cJSON_AddStringToObject(j, "exr", o->exr_path);
    cJSON_AddNumberToObject(j, "width", run->width * count);
    cJSON_AddNumberToObject(j, "height", run->height);
    cJSON_AddNumberToObject(j, "panel_width", run->width);
    cli_json_add_number(j, "exposure", exposure);
    cli_json_add_number(j, "exposure_ev", log2(exposure));
    cJSON_AddStringToObject(j, "exposure_from", mode_names[panels[0].mode]);
    cli_json_add_doubles(j, "car_paint_nodes",
                         (const double[]){run->paint_nodes[0], run->paint_nodes[1],
                                          run->paint_nodes[2]},
                         3);
    cJSON *list = cJSON_AddArrayToObject(j, "panels");
    for (int k = 0; k < count; ++k) {
        const panel *p = &panels[k];
        cJSON *q = cJSON_CreateObject();
        cJSON_AddStringToObject(q, "mode", mode_names[p->mode]);
        cJSON_AddNumberToObject(q, "lights", p->light_count);
        cJSON_AddBoolToObject(q, "sun_light", p->sun_light);
        cli_json_add_number(q, "scale", p->scale);
        cli_json_add_number(q, "nits_per_unit", p->nits_per_unit);
        cli_json_add_number(q, "samples_mean", p->samples_mean);
        cJSON_AddNumberToObject(q, "samples_most", p->samples_most);
        cli_json_add_number(q, "elapsed_s", p->elapsed_s);
        cli_json_add_number(q, "relative_error_mean", p->error_mean);
        cli_json_add_number(q, "relative_error_p95", p->error_p95);
        cli_json_add_number(q, "grey_mean", p->grey.mean);
        cli_json_add_number(q, "grey_lit_mean", p->grey.lit_mean);
        cli_json_add_number(q, "grey_mean_error", p->grey.mean_error);
        cli_json_add_number(q, "grey_lit_mean_error", p->grey.lit_mean_error);
        cJSON_AddNumberToObject(q, "grey_pixels", (double)p->grey.pixels);
        cJSON_AddNumberToObject(q, "grey_pixels_expected", (double)p->grey.pixels_expected);
        cJSON_AddNumberToObject(q, "dropped_contributions", (double)p->dropped_contributions);
        cJSON_AddBoolToObject(q, "applicable", !p->not_applicable);
        if (p->not_applicable) {
            cJSON_AddStringToObject(q, "not_applicable", no_sun_reason);
            cJSON_AddStringToObject(q, "shows", mode_names[MODE_EXTRACT]);
        }
        if (p->correction)
            cJSON_AddItemReferenceToObject(q, "correction", p->correction);
        cJSON_AddItemToArray(list, q);
    }
    return j;
}

static void print_text(const probe_run *run, const panel *panels, int count, double exposure)
{
    const options *o = run->o;
    printf("%s -> %s%s%s (%d x %d)\n", o->input, o->output_path, o->exr_path ? ", " : "",
           o->exr_path ? o->exr_path : "", run->width * count, run->height);
    for (int k = 0; k < count; ++k) {
        const panel *p = &panels[k];
        printf("  %-11s ", mode_names[p->mode]);
        if (p->not_applicable) {
            printf("not applicable: %s; the panel repeats the extracted render\n",
                   no_sun_reason);
            continue;
        }
        if (p->mode == MODE_OFF)
            printf("the map alone, no parallel lights");
        else
            printf("%d parallel light%s%s + residual", p->light_count,
                   p->light_count == 1 ? "" : "s", p->sun_light ? " (sun among them)" : "");
        /* As `sunlit correct` says it: the scale asked for when it was not
         * applied (not daylight, an overcast fitted sky, a clipped sun). */
        double asked = 1.0;
        char kept[64] = "";
        if (p->correction && correct_scale_not_applied(p->correction, &asked))
            snprintf(kept, sizeof kept, "; asked %.4g", asked);
        if (p->mode == MODE_COMPENSATE) {
            const cJSON *c = p->correction;
            printf(", sources x %.4g (sun:sky %.3g, target %.3g%s%s)", p->scale,
                   cJSON_GetNumberValue(cJSON_GetObjectItem(c, "ratio_before")),
                   cJSON_GetNumberValue(cJSON_GetObjectItem(c, "target_ratio")),
                   cJSON_IsTrue(cJSON_GetObjectItem(c, "already_met"))
                       ? ": already met, unchanged"
                       : "",
                   kept);
        } else if (p->mode == MODE_RECONSTRUCT) {
            printf(", sources x %.4g (sun E_n %.5g lx -> %.5g lx%s)", p->scale,
                   cJSON_GetNumberValue(cJSON_GetObjectItem(p->correction,
                                                            "sun_flux_measured_lx")),
                   cJSON_GetNumberValue(cJSON_GetObjectItem(p->correction,
                                                            "sun_flux_corrected_lx")),
                   kept);
        }
        printf("\n              %.1f samples/pixel (most %d), %.2f s, estimated error %.2f%% "
               "mean, %.2f%% p95; grey sphere lit side %.5g\n",
               p->samples_mean, p->samples_most, p->elapsed_s, 100.0 * p->error_mean,
               100.0 * p->error_p95, p->grey.lit_mean);
        if (p->dropped_contributions > 0)
            printf("              warning: %lld light terms were too bright for the renderer's "
                   "float and left out (black, not saturated): this panel is darker than its "
                   "light\n",
                   (long long)p->dropped_contributions);
        /* The correction's own warnings, as `sunlit correct` prints them:
         * not_daylight says why a compensated panel looks extracted. */
        if (p->correction)
            correct_print_warnings(p->correction, "              ");
    }
    printf("  exposure x %.5g (%+.2f EV) puts the %s grey sphere's lit side at mid grey "
           "(%.2f linear)\n",
           exposure, log2(exposure), mode_labels[panels[0].mode], PROBE_MID_GREY);
}

/* After a usage error's one line (already on stderr): where the usage is. */
static int usage_error(void)
{
    fputs("sunlit probe: see `sunlit probe --help`\n", stderr);
    return 2;
}

int sunlit_cmd_probe(int argc, char **argv)
{
    options o;
    memset(&o, 0, sizeof o);
    map_options_init(&o.map);
    correct_options_init(&o.correct);
    o.mode = MODE_EXTRACT;
    o.width = 480;
    o.samples = 64;
    o.max_bounces = 8;
    sunlit_render_params defaults;
    sunlit_render_params_init(&defaults);
    o.sampler = defaults.sampler;
    int code = parse(&o, argc, argv);
    if (code)
        return code < 0 ? 0 : usage_error();
    if (correct_options_resolve(&o.correct, "probe", o.mode == MODE_RECONSTRUCT))
        return usage_error();
    if (cli_require_exr("probe", "--exr", o.exr_path))
        return usage_error();
    cli_outputs outputs;
    cli_outputs_init(&outputs, "probe");
    cli_outputs_input(&outputs, "FILE", o.input);
    cli_outputs_add(&outputs, "-o", o.output_path);
    cli_outputs_add(&outputs, "--exr", o.exr_path);
    int refused = cli_outputs_check(&outputs);
    if (refused)
        return refused == 2 ? usage_error() : refused;

    probe_run run;
    memset(&run, 0, sizeof run);
    run.o = &o;
    run.width = o.width;
    run.height = probe_height(o.width);
    int need_detection = o.compare || o.mode != MODE_OFF;
    if (need_detection) {
        if (map_load_and_detect("probe", o.input, &o.map, &run.map, &run.extraction, NULL))
            return 1;
    } else {
        sunlit_status status = sunlit_image_load(o.input, &run.map);
        if (status == SUNLIT_OK && o.map.nits_per_unit > 0.0)
            status = sunlit_image_set_nits_per_unit(run.map, o.map.nits_per_unit);
        if (status != SUNLIT_OK) {
            fprintf(stderr, "sunlit probe: %s\n", cli_error_message(status));
            sunlit_image_destroy(run.map);
            return 1;
        }
    }

    panel panels[3];
    memset(panels, 0, sizeof panels);
    int count = 0;
    if (o.compare) {
        panels[0].mode = MODE_OFF;
        panels[1].mode = MODE_EXTRACT;
        panels[2].mode = o.mode;
        count = 3;
    } else {
        panels[0].mode = o.mode;
        count = 1;
    }

    int failed = 0;
    sunlit_device_params device_params;
    sunlit_device_params_init(&device_params);
    device_params.thread_count = o.threads;
    sunlit_status status = sunlit_device_create(&device_params, &run.device);
    if (status == SUNLIT_OK)
        status = sunlit_scene_create(run.device, &run.scene);
    if (status == SUNLIT_OK)
        status = probe_scene_build(run.scene, run.paint_nodes);
    if (status != SUNLIT_OK)
        failed = fail(status);
    /* A correction needs a detected sun. Alone it is asked for the
     * impossible (an error); in --compare its panel is marked not
     * applicable and repeats the extracted render, so the strip keeps its
     * three panels and the off/extract comparison is still written. */
    int no_sun = need_detection && sunlit_extraction_source_count(run.extraction) <= 0;
    if (no_sun && !o.compare && (o.mode == MODE_COMPENSATE || o.mode == MODE_RECONSTRUCT)) {
        fprintf(stderr,
                "sunlit probe: %s: %s; --mode %s needs a detected sun (--mode off or "
                "extract renders this map; --compare shows the correction as not "
                "applicable)\n",
                o.input, no_sun_reason, mode_names[o.mode]);
        failed = 1;
    }
    for (int k = 0; k < count && !failed; ++k) {
        if (no_sun && k == 2) {
            panel *q = &panels[2];
            size_t values = (size_t)run.width * (size_t)run.height * 4;
            probe_mode mode = q->mode;
            *q = panels[1];
            q->mode = mode;
            q->not_applicable = 1;
            q->correction = NULL;
            q->rgba = malloc(values * sizeof(float));
            if (!q->rgba) {
                fprintf(stderr, "sunlit probe: out of memory\n");
                failed = 1;
            } else {
                memcpy(q->rgba, panels[1].rgba, values * sizeof(float));
            }
            continue;
        }
        failed = render_panel(&run, &panels[k]);
    }

    double exposure = 1.0;
    if (!failed) {
        exposure = probe_exposure(panels[0].grey.lit_mean);
        failed = write_pictures(&run, &outputs, panels, count, exposure);
    }
    /* All or none: a failing --exr leaves no picture behind. */
    if (failed)
        cli_outputs_abort(&outputs);
    else if (cli_outputs_commit(&outputs))
        failed = 1;
    if (!failed) {
        if (o.json) {
            cJSON *report = report_json(&run, panels, count, exposure);
            cli_print_json_line(report);
            cJSON_Delete(report);
        } else {
            print_text(&run, panels, count, exposure);
        }
    }
    for (int k = 0; k < count; ++k) {
        free(panels[k].rgba);
        cJSON_Delete(panels[k].correction);
    }
    sunlit_scene_destroy(run.scene);
    sunlit_device_destroy(run.device);
    sunlit_extraction_destroy(run.extraction);
    sunlit_image_destroy(run.map);
    return failed;
}
